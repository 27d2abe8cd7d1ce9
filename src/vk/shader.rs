//! Run-time GLSL → SPIR-V compilation with shaderc, cached in memory and on disk.
//!
//! A cache key is a stable 64-bit FNV-1a hash of everything that can change the output:
//! the stage file's text, the text of every file it includes (transitively), the `#define`s,
//! the compile options and the shaderc/lamina versions. The same key always means the same
//! SPIR-V, so a warm disk cache lets a new process skip shaderc entirely.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

use crate::error::{Error, Result};

/// Where GLSL text comes from: the files embedded at build time, or a directory on disk
/// (`LAMINA_GLSL_DIR`) so a student can edit shaders without rebuilding.
#[derive(Clone, Debug)]
pub(crate) enum ShaderSource {
    /// `(file name, text)` pairs compiled into the binary.
    Embedded(&'static [(&'static str, &'static str)]),
    /// A folder holding the same file names.
    Dir(PathBuf),
}

impl ShaderSource {
    /// The text of `name`, or an error naming it.
    pub fn read(&self, name: &str) -> Result<String> {
        match self {
            ShaderSource::Embedded(files) => files
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, t)| (*t).to_string())
                .ok_or_else(|| Error::input(name, "no such shader file")),
            ShaderSource::Dir(dir) => {
                let p = dir.join(name);
                std::fs::read_to_string(&p).map_err(|e| Error::io(p, e))
            }
        }
    }
}

/// One compile request.
#[derive(Clone, Debug)]
pub(crate) struct ShaderDesc<'a> {
    /// Stage file name, e.g. `main.frag`; the stage is taken from the extension.
    pub file: &'a str,
    /// `#define NAME VALUE` pairs (value may be empty).
    pub defines: &'a [(String, String)],
}

/// Counters for the stats JSON: how often shaderc actually ran.
#[derive(Debug, Default)]
pub(crate) struct ShaderCacheStats {
    /// Compiles (misses in both caches).
    pub compiles: AtomicU32,
    /// Disk-cache hits.
    pub disk_hits: AtomicU32,
    /// In-memory hits.
    pub memory_hits: AtomicU32,
    /// Nanoseconds spent in `compile` (hashing, cache reads and shaderc).
    pub nanos: AtomicU64,
}

impl ShaderCacheStats {
    /// Total time spent obtaining SPIR-V, ms.
    pub fn time_ms(&self) -> f64 {
        self.nanos.load(Ordering::Relaxed) as f64 / 1e6
    }
}

/// The compiler and its two cache levels.
pub(crate) struct ShaderCompiler {
    compiler: shaderc::Compiler,
    source: ShaderSource,
    memory: HashMap<u64, Arc<Vec<u32>>>,
    disk: Option<PathBuf>,
    /// Cache counters.
    pub stats: ShaderCacheStats,
}

fn fnv1a(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= *b as u64;
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    // A separator so ("ab","c") and ("a","bc") differ.
    *hash ^= 0xff;
    *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
}

/// The `"name"` of each `#include "name"` line in `text`.
fn includes_of(text: &str) -> impl Iterator<Item = &str> {
    text.lines().filter_map(|l| {
        let rest = l.trim_start().strip_prefix("#include")?.trim();
        rest.strip_prefix('"')?.split('"').next()
    })
}

fn stage_of(file: &str) -> Result<shaderc::ShaderKind> {
    match file.rsplit('.').next() {
        Some("vert") => Ok(shaderc::ShaderKind::Vertex),
        Some("frag") => Ok(shaderc::ShaderKind::Fragment),
        Some("comp") => Ok(shaderc::ShaderKind::Compute),
        _ => Err(Error::input(file, "unknown shader stage (expected .vert, .frag or .comp)")),
    }
}

/// The default disk cache folder: `LAMINA_CACHE_DIR`, else `$XDG_CACHE_HOME/lamina`, else
/// `~/.cache/lamina`. `LAMINA_CACHE_DIR=off` disables the disk cache.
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

impl ShaderCompiler {
    /// A compiler reading `source`, caching on disk under `disk` (if any).
    pub fn new(source: ShaderSource, disk: Option<PathBuf>) -> Result<Self> {
        let compiler =
            shaderc::Compiler::new().map_err(|e| Error::Shader { file: "<shaderc>".into(), message: e.to_string() })?;
        Ok(Self { compiler, source, memory: HashMap::new(), disk, stats: Default::default() })
    }

    fn key(&self, desc: &ShaderDesc<'_>) -> Result<u64> {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        fnv1a(&mut h, env!("CARGO_PKG_VERSION").as_bytes());
        fnv1a(&mut h, b"shaderc-0.10 vulkan1.3 O");
        let mut pending = vec![desc.file.to_string()];
        let mut seen = std::collections::BTreeMap::new();
        while let Some(name) = pending.pop() {
            if seen.contains_key(&name) {
                continue;
            }
            let text = self.source.read(&name)?;
            pending.extend(includes_of(&text).map(str::to_string));
            seen.insert(name, text);
        }
        for (name, text) in &seen {
            fnv1a(&mut h, name.as_bytes());
            fnv1a(&mut h, text.as_bytes());
        }
        let mut defines = desc.defines.to_vec();
        defines.sort();
        for (k, v) in &defines {
            fnv1a(&mut h, k.as_bytes());
            fnv1a(&mut h, v.as_bytes());
        }
        Ok(h)
    }

    /// SPIR-V for `desc`, from memory, disk, or shaderc (in that order).
    pub fn compile(&mut self, desc: &ShaderDesc<'_>) -> Result<Arc<Vec<u32>>> {
        let t0 = std::time::Instant::now();
        let result = self.lookup_or_compile(desc);
        self.stats.nanos.fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
        result
    }

    fn lookup_or_compile(&mut self, desc: &ShaderDesc<'_>) -> Result<Arc<Vec<u32>>> {
        let key = self.key(desc)?;
        if let Some(spv) = self.memory.get(&key) {
            self.stats.memory_hits.fetch_add(1, Ordering::Relaxed);
            return Ok(spv.clone());
        }
        let path = self.disk.as_ref().map(|d| d.join(format!("{key:016x}.spv")));
        if let Some(spv) = path.as_ref().and_then(|p| read_spirv(p)) {
            self.stats.disk_hits.fetch_add(1, Ordering::Relaxed);
            let spv = Arc::new(spv);
            self.memory.insert(key, spv.clone());
            return Ok(spv);
        }
        let spv = Arc::new(self.run_shaderc(desc)?);
        self.stats.compiles.fetch_add(1, Ordering::Relaxed);
        if let Some(p) = path {
            write_spirv(&p, &spv);
        }
        self.memory.insert(key, spv.clone());
        Ok(spv)
    }

    fn run_shaderc(&self, desc: &ShaderDesc<'_>) -> Result<Vec<u32>> {
        let shader_err = |message: String| Error::Shader { file: desc.file.to_string(), message };
        let text = self.source.read(desc.file)?;
        let mut opts = shaderc::CompileOptions::new().map_err(|e| shader_err(e.to_string()))?;
        opts.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_3 as u32);
        opts.set_source_language(shaderc::SourceLanguage::GLSL);
        opts.set_optimization_level(shaderc::OptimizationLevel::Performance);
        opts.set_generate_debug_info();
        for (k, v) in desc.defines {
            opts.add_macro_definition(k, (!v.is_empty()).then_some(v.as_str()));
        }
        let source = self.source.clone();
        opts.set_include_callback(move |name, _kind, _from, _depth| {
            source
                .read(name)
                .map(|content| shaderc::ResolvedInclude { resolved_name: name.to_string(), content })
                .map_err(|e| e.to_string())
        });
        let out = self
            .compiler
            .compile_into_spirv(&text, stage_of(desc.file)?, desc.file, "main", Some(&opts))
            .map_err(|e| shader_err(e.to_string()))?;
        if out.get_num_warnings() > 0 {
            log::warn!("{}: {}", desc.file, out.get_warning_messages());
        }
        Ok(out.as_binary().to_vec())
    }
}

fn read_spirv(path: &std::path::Path) -> Option<Vec<u32>> {
    let bytes = std::fs::read(path).ok()?;
    if bytes.len() < 20 || bytes.len() % 4 != 0 {
        return None;
    }
    let words: Vec<u32> = bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    // A truncated or foreign file is a miss, not an error: recompiling is always safe.
    (words[0] == 0x0723_0203).then_some(words)
}

fn write_spirv(path: &std::path::Path, words: &[u32]) {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let Some(dir) = path.parent() else { return };
    // Write to a temporary name and rename, so a concurrent reader never sees half a file.
    let tmp = dir.join(format!(
        ".{}.{}",
        std::process::id(),
        path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default()
    ));
    let ok = std::fs::create_dir_all(dir)
        .and_then(|_| std::fs::write(&tmp, &bytes))
        .and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = ok {
        log::warn!("could not write shader cache {}: {e}", path.display());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn include_scan_finds_quoted_names() {
        let t = "#version 450\n  #include \"a.glsl\"\n#include \"b.glsl\" // x\nvoid main(){}";
        assert_eq!(includes_of(t).collect::<Vec<_>>(), vec!["a.glsl", "b.glsl"]);
    }

    #[test]
    fn key_changes_with_defines_and_includes() {
        static A: &[(&str, &str)] = &[("x.frag", "#include \"i.glsl\"\nvoid main(){}"), ("i.glsl", "// one")];
        static B: &[(&str, &str)] = &[("x.frag", "#include \"i.glsl\"\nvoid main(){}"), ("i.glsl", "// two")];
        let a = ShaderCompiler::new(ShaderSource::Embedded(A), None).unwrap();
        let b = ShaderCompiler::new(ShaderSource::Embedded(B), None).unwrap();
        let d0 = ShaderDesc { file: "x.frag", defines: &[] };
        let defs = [("HAS_X".to_string(), String::new())];
        let d1 = ShaderDesc { file: "x.frag", defines: &defs };
        assert_ne!(a.key(&d0).unwrap(), b.key(&d0).unwrap(), "include text must change the key");
        assert_ne!(a.key(&d0).unwrap(), a.key(&d1).unwrap(), "defines must change the key");
        assert_eq!(a.key(&d1).unwrap(), a.key(&d1).unwrap());
    }

    #[test]
    fn compile_error_names_file_and_line() {
        static S: &[(&str, &str)] = &[("bad.frag", "#version 450\nvoid main() {\n  undefined_thing();\n}\n")];
        let mut c = ShaderCompiler::new(ShaderSource::Embedded(S), None).unwrap();
        let err = c.compile(&ShaderDesc { file: "bad.frag", defines: &[] }).unwrap_err().to_string();
        assert!(err.contains("bad.frag:3"), "{err}");
    }
}
