//! The GLSL in `glsl/`, embedded at build time so the library is self-contained.
//! Set `LAMINA_GLSL_DIR=glsl` to compile from the folder instead (edit without rebuilding).

use crate::vk::shader::{ShaderFiles, ShaderSource};

/// `(file name, text)` of every file in `glsl/`.
pub static EMBEDDED: &[(&str, &str)] = &[
    ("bindings.glsl", include_str!("../../glsl/bindings.glsl")),
    ("uv.glsl", include_str!("../../glsl/uv.glsl")),
    ("normal_mapping.glsl", include_str!("../../glsl/normal_mapping.glsl")),
    ("bump_mapping.glsl", include_str!("../../glsl/bump_mapping.glsl")),
    ("lighting.glsl", include_str!("../../glsl/lighting.glsl")),
    ("environment.glsl", include_str!("../../glsl/environment.glsl")),
    ("output.glsl", include_str!("../../glsl/output.glsl")),
    ("surface.glsl", include_str!("../../glsl/surface.glsl")),
    ("parallax.glsl", include_str!("../../glsl/parallax.glsl")),
    ("displace.tesc", include_str!("../../glsl/displace.tesc")),
    ("displace.tese", include_str!("../../glsl/displace.tese")),
    ("shadow.glsl", include_str!("../../glsl/shadow.glsl")),
    ("shadow.vert", include_str!("../../glsl/shadow.vert")),
    ("shadow.frag", include_str!("../../glsl/shadow.frag")),
    ("objects.glsl", include_str!("../../glsl/objects.glsl")),
    ("main.vert", include_str!("../../glsl/main.vert")),
    ("main.frag", include_str!("../../glsl/main.frag")),
    ("lecture_bump.vert", include_str!("../../glsl/lecture_bump.vert")),
    ("lecture_bump.frag", include_str!("../../glsl/lecture_bump.frag")),
    ("sky.vert", include_str!("../../glsl/sky.vert")),
    ("sky.frag", include_str!("../../glsl/sky.frag")),
    ("floor.vert", include_str!("../../glsl/floor.vert")),
    ("floor.frag", include_str!("../../glsl/floor.frag")),
    ("stress.comp", include_str!("../../glsl/stress.comp")),
];

/// The embedded files, or `LAMINA_GLSL_DIR` when set; with either, the generated
/// `constants.glsl` (see [`super::constants`]).
pub fn source() -> ShaderSource {
    let files = match std::env::var_os("LAMINA_GLSL_DIR") {
        Some(dir) => ShaderFiles::Dir(dir.into()),
        None => ShaderFiles::Embedded(EMBEDDED),
    };
    ShaderSource { files, generated: vec![("constants.glsl", super::constants::glsl())] }
}
