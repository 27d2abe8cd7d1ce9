//! Links glslang's static libraries after shaderc.
//!
//! Why: Debian 12's `libshaderc_combined.a` (used by shaderc's `prefer-static-linking`)
//! does not contain glslang, so linking fails with undefined `glslang::…` symbols unless
//! glslang's own static archives are named too.
fn main() {
    println!("cargo:rerun-if-changed=build.rs");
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
