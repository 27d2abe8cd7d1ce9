//! Two jobs.
//!
//! 1. Links glslang's static libraries after shaderc. Why: Debian 12's
//!    `libshaderc_combined.a` (used by shaderc's `prefer-static-linking`) does not contain
//!    glslang, so linking fails with undefined `glslang::…` symbols unless glslang's own static
//!    archives are named too.
//! 2. Fingerprints the code: `LAMINA_SOURCE_HASH` is a hash of every file under `src/`, of
//!    `Cargo.toml` and of `Cargo.lock`. The disk caches of data that lamina's own code derives
//!    (procedural textures, mip chains, tangent frames) mix it into their keys, so a build
//!    whose code differs in any way never reads what another build wrote, without anyone
//!    having to remember to bump a version.
use std::path::{Path, PathBuf};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rustc-env=LAMINA_SOURCE_HASH={:016x}", source_hash());
    let dir = std::env::var("SHADERC_LIB_DIR").unwrap_or_else(|_| "/usr/lib/x86_64-linux-gnu".into());
    println!("cargo:rustc-link-search=native={dir}");
    for lib in [
        "glslang",
        "MachineIndependent",
        "OSDependent",
        "GenericCodeGen",
        "OGLCompiler",
        "SPIRV",
        "SPIRV-Tools-opt",
        "SPIRV-Tools",
    ] {
        println!("cargo:rustc-link-lib=static={lib}");
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
}

/// FNV-1a over the sorted paths and contents of `src/**`, `Cargo.toml` and `Cargo.lock`.
fn source_hash() -> u64 {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() { walk(&p, out) } else { out.push(p) }
        }
    }
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into()));
    let mut files = Vec::new();
    walk(&root.join("src"), &mut files);
    files.push(root.join("Cargo.toml"));
    files.push(root.join("Cargo.lock"));
    files.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut add = |bytes: &[u8]| {
        for b in bytes.iter().chain((bytes.len() as u64).to_le_bytes().iter()) {
            h = (h ^ *b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for f in &files {
        add(f.strip_prefix(&root).unwrap_or(f).to_string_lossy().as_bytes());
        add(&std::fs::read(f).unwrap_or_default());
    }
    h
}
