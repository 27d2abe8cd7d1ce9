//! Every number the Rust side and the GLSL side must agree on, written once, here: binding
//! numbers of both descriptor sets, vertex-stream locations, map kinds, mode values and the
//! uber-shader's mode bits. The GLSL side never spells them: [`glsl`] generates the include
//! `constants.glsl` from these definitions, and the shader compiler serves it beside the files
//! of `glsl/` (its text is part of every shader cache key). A test checks that no GLSL file
//! defines or hard-codes any of them.

use std::fmt::Write;

use crate::scene::{MAX_LIGHTS, MapKind};

/// Set 0 (once per frame): binding numbers.
pub(crate) mod set0 {
    /// `FrameUniforms`: camera, ambient light, lights.
    pub const FRAME_UNIFORMS: u32 = 0;
    /// The environment cube map.
    pub const ENVIRONMENT: u32 = 1;
}

/// Set 1 (per material): binding numbers.
pub(crate) mod set1 {
    use crate::scene::MapKind;

    /// `MaterialUniforms`: factors, flags, per-map uv transforms.
    pub const MATERIAL_UNIFORMS: u32 = 0;

    /// The binding of map `kind`: one after the uniforms, in map-kind order.
    pub const fn map(kind: MapKind) -> u32 {
        kind as u32 + 1
    }
}

/// Set 2 (the scene's shadow maps, when a light casts shadows): binding numbers.
pub(crate) mod set2 {
    /// The shadow map of the light in packed slot `slot` (directional, then point, then
    /// spot lights, as in the frame uniforms): a 2D array (cascades; one layer for a spot)
    /// or six cube faces (point).
    pub const fn shadow_map(slot: usize) -> u32 {
        slot as u32
    }
}

/// The numerical-stability harness's one set (`stress.comp`): binding numbers.
pub(crate) mod stress {
    /// The input records (storage, read).
    pub const INPUTS: u32 = 0;
    /// The results (storage, written).
    pub const OUTPUTS: u32 = 1;
}

/// The cube-map face conventions (Vulkan's table of major axes): face `f` is seen along
/// `AXIS[f]`; a direction `d` lands at `s = (d·S[f] / d·AXIS[f] + 1) / 2`, `t = (d·T[f] /
/// d·AXIS[f] + 1) / 2`. Point-light shadow passes render each face through a matrix built
/// from these; the shader rebuilds a face's projection from the same axes (`shadow_cube`).
pub(crate) mod cube {
    use glam::Vec3;
    /// Major axis of each face, in Vulkan's order +X, −X, +Y, −Y, +Z, −Z.
    pub const AXIS: [Vec3; 6] = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    /// The direction of increasing `s`.
    pub const S: [Vec3; 6] = [Vec3::NEG_Z, Vec3::Z, Vec3::X, Vec3::X, Vec3::X, Vec3::NEG_X];
    /// The direction of increasing `t`.
    pub const T: [Vec3; 6] = [Vec3::NEG_Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z, Vec3::NEG_Y, Vec3::NEG_Y];
}

/// Vertex stream locations (= vertex-buffer binding numbers).
pub(crate) mod stream {
    /// Object-space position.
    pub const POSITION: u32 = 0;
    /// Object-space normal.
    pub const NORMAL: u32 = 1;
    /// Texture coordinate set 0.
    pub const UV: u32 = 2;
    /// MikkTSpace tangent (xyz + handedness).
    pub const TANGENT: u32 = 3;
    /// Texture coordinate set 1.
    pub const UV1: u32 = 4;
    /// The per-instance stream of the drawn objects' transforms (the frame's object buffer):
    /// its vertex-buffer binding.
    pub const OBJECT: u32 = 5;
    /// `mat4` object -> eye space, from the object stream (4 locations).
    pub const MODEL: u32 = 5;
    /// `mat4` normal matrix and mirror sign, from the object stream (4 locations).
    pub const NORMAL_MATRIX: u32 = 9;
    /// Every location with its GLSL name, in location order.
    pub const ALL: [(&str, u32); 7] = [
        ("POSITION", POSITION),
        ("NORMAL", NORMAL),
        ("UV", UV),
        ("TANGENT", TANGENT),
        ("UV1", UV1),
        ("MODEL", MODEL),
        ("NORMAL_MATRIX", NORMAL_MATRIX),
    ];
}

/// The values of the variant key's mode fields (`#define`s in a specialised variant, bit
/// fields of `material.flags.y` in the uber-shader).
pub(crate) mod mode {
    /// Bump from texel-space central differences along the tangent frame.
    pub const BUMP_TEXEL: u8 = 0;
    /// Bump from the screen-space surface gradient.
    pub const BUMP_SURFACE_GRADIENT: u8 = 1;
    /// `(r·v)^α`.
    pub const SPECULAR_PHONG: u8 = 0;
    /// `(h·n)^α`.
    pub const SPECULAR_BLINN_PHONG: u8 = 1;
    /// Opaque.
    pub const ALPHA_OPAQUE: u8 = 0;
    /// Alpha test against the cutoff.
    pub const ALPHA_MASK: u8 = 1;
    /// Blended "over", back to front.
    pub const ALPHA_BLEND: u8 = 2;
    /// No environment.
    pub const ENV_NONE: u8 = 0;
    /// Environment reflection.
    pub const ENV_REFLECT: u8 = 1;
    /// Environment refraction.
    pub const ENV_REFRACT: u8 = 2;
    /// No shadow map (a light slot's `SHADOW_FILTER_<slot>`).
    pub const SHADOW_NONE: u8 = 0;
    /// One hardware 2×2 compare lookup.
    pub const SHADOW_HARDWARE: u8 = 1;
    /// 3×3 lookups.
    pub const SHADOW_PCF3: u8 = 2;
    /// 5×5 lookups.
    pub const SHADOW_PCF5: u8 = 3;
    /// 7×7 lookups.
    pub const SHADOW_PCF7: u8 = 4;
    /// A rotated 16-tap Poisson disk.
    pub const SHADOW_POISSON: u8 = 5;
    /// No parallax.
    pub const PARALLAX_NONE: u8 = 0;
    /// Offset mapping with offset limiting.
    pub const PARALLAX_OFFSET: u8 = 1;
    /// Steep parallax (layered march).
    pub const PARALLAX_STEEP: u8 = 2;
    /// Parallax occlusion mapping (march + secant refinement).
    pub const PARALLAX_OCCLUSION: u8 = 3;
    /// Relief mapping (march + binary refinement).
    pub const PARALLAX_RELIEF: u8 = 4;
    /// Every mode value with its GLSL name.
    pub const ALL: [(&str, u8); 21] = [
        ("BUMP_TEXEL", BUMP_TEXEL),
        ("BUMP_SURFACE_GRADIENT", BUMP_SURFACE_GRADIENT),
        ("SPECULAR_PHONG", SPECULAR_PHONG),
        ("SPECULAR_BLINN_PHONG", SPECULAR_BLINN_PHONG),
        ("ALPHA_OPAQUE", ALPHA_OPAQUE),
        ("ALPHA_MASK", ALPHA_MASK),
        ("ALPHA_BLEND", ALPHA_BLEND),
        ("ENV_NONE", ENV_NONE),
        ("ENV_REFLECT", ENV_REFLECT),
        ("ENV_REFRACT", ENV_REFRACT),
        ("SHADOW_NONE", SHADOW_NONE),
        ("SHADOW_HARDWARE", SHADOW_HARDWARE),
        ("SHADOW_PCF3", SHADOW_PCF3),
        ("SHADOW_PCF5", SHADOW_PCF5),
        ("SHADOW_PCF7", SHADOW_PCF7),
        ("SHADOW_POISSON", SHADOW_POISSON),
        ("PARALLAX_NONE", PARALLAX_NONE),
        ("PARALLAX_OFFSET", PARALLAX_OFFSET),
        ("PARALLAX_STEEP", PARALLAX_STEEP),
        ("PARALLAX_OCCLUSION", PARALLAX_OCCLUSION),
        ("PARALLAX_RELIEF", PARALLAX_RELIEF),
    ];
}

/// Where each mode lives in `material.flags.y` (two bits each; two single-bit switches).
pub(crate) mod mode_bits {
    /// Bump mode, 2 bits.
    pub const BUMP_SHIFT: u32 = 0;
    /// Specular model, 2 bits.
    pub const SPECULAR_SHIFT: u32 = 2;
    /// Alpha mode, 2 bits.
    pub const ALPHA_SHIFT: u32 = 4;
    /// Environment mode, 2 bits.
    pub const ENV_SHIFT: u32 = 6;
    /// DirectX-style (green-down) normal map, 1 bit.
    pub const GREEN_DOWN_BIT: u32 = 8;
    /// Two-channel normal map, 1 bit.
    pub const TWO_CHANNEL_BIT: u32 = 9;
    /// Parallax mode, 3 bits.
    pub const PARALLAX_SHIFT: u32 = 10;
    /// Parallax self-shadowing, 1 bit.
    pub const PARALLAX_SHADOW_BIT: u32 = 13;
    /// Parallax uv clipping, 1 bit.
    pub const PARALLAX_CLIP_BIT: u32 = 14;
    /// Octahedral normal map, 1 bit.
    pub const OCTAHEDRAL_BIT: u32 = 15;
    /// Specular anti-aliasing (Toksvig), 1 bit.
    pub const SPECULAR_AA_BIT: u32 = 16;
    /// Every field with its GLSL name.
    pub const ALL: [(&str, u32); 11] = [
        ("MODE_BUMP_SHIFT", BUMP_SHIFT),
        ("MODE_SPECULAR_SHIFT", SPECULAR_SHIFT),
        ("MODE_ALPHA_SHIFT", ALPHA_SHIFT),
        ("MODE_ENV_SHIFT", ENV_SHIFT),
        ("MODE_GREEN_DOWN_BIT", GREEN_DOWN_BIT),
        ("MODE_TWO_CHANNEL_BIT", TWO_CHANNEL_BIT),
        ("MODE_PARALLAX_SHIFT", PARALLAX_SHIFT),
        ("MODE_PARALLAX_SHADOW_BIT", PARALLAX_SHADOW_BIT),
        ("MODE_PARALLAX_CLIP_BIT", PARALLAX_CLIP_BIT),
        ("MODE_OCTAHEDRAL_BIT", OCTAHEDRAL_BIT),
        ("MODE_SPECULAR_AA_BIT", SPECULAR_AA_BIT),
    ];
}

/// The GLSL name of map `kind`'s upper-case stem: `DIFFUSE`, `OBJECT_NORMAL`, `LIGHT`.
pub(crate) fn map_stem(kind: MapKind) -> String {
    kind.name().to_uppercase()
}

/// The text of the generated include `constants.glsl`.
pub(crate) fn glsl() -> String {
    let mut s = String::from(
        "// Generated by lamina from src/render/constants.rs at run time: do not edit, and do not\n\
         // write these numbers anywhere else in the GLSL.\n\n",
    );
    let mut define = |name: &str, value: String| {
        let _ = writeln!(s, "#define {name} {value}");
    };
    define("MAX_LIGHTS", MAX_LIGHTS.to_string());
    define("FLAT_LIGHTS_LOCATION", super::variant::FLAT_LIGHTS_LOCATION.to_string());
    for k in MapKind::ALL {
        define(&format!("MAP_{}", map_stem(k)), (k as u32).to_string());
    }
    define("MAP_COUNT", MapKind::COUNT.to_string());
    define("FRAME_UNIFORMS_BINDING", set0::FRAME_UNIFORMS.to_string());
    define("ENVIRONMENT_BINDING", set0::ENVIRONMENT.to_string());
    define("MATERIAL_UNIFORMS_BINDING", set1::MATERIAL_UNIFORMS.to_string());
    define("STRESS_INPUTS_BINDING", stress::INPUTS.to_string());
    define("STRESS_OUTPUTS_BINDING", stress::OUTPUTS.to_string());
    for k in MapKind::ALL {
        define(&format!("{}_MAP_BINDING", map_stem(k)), set1::map(k).to_string());
    }
    for slot in 0..MAX_LIGHTS {
        define(&format!("SHADOW_MAP_{slot}_BINDING"), set2::shadow_map(slot).to_string());
    }
    for (name, loc) in stream::ALL {
        define(&format!("LOCATION_{name}"), loc.to_string());
    }
    for (name, v) in mode::ALL {
        define(name, v.to_string());
    }
    for (name, v) in mode_bits::ALL {
        define(name, v.to_string());
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names the generated include defines.
    fn generated_names() -> Vec<String> {
        glsl()
            .lines()
            .filter_map(|l| l.strip_prefix("#define "))
            .map(|l| l.split(' ').next().unwrap_or("").to_string())
            .collect()
    }

    #[test]
    fn no_glsl_file_defines_or_hard_codes_a_shared_constant() {
        let names = generated_names();
        assert!(names.len() > 30, "{names:?}");
        for (file, text) in super::super::shaders::EMBEDDED {
            for line in text.lines().map(str::trim) {
                if let Some(rest) = line.strip_prefix("#define ") {
                    let name = rest.split_whitespace().next().unwrap_or("");
                    assert!(!names.iter().any(|n| n == name), "{file} defines {name}, which constants.glsl owns");
                }
                // Descriptor bindings and vertex-input locations are Rust's; varyings between
                // stages (GLSL's own) may be numbered in place.
                if line.contains("binding =") {
                    let value = line.split("binding =").nth(1).unwrap_or("").trim_start();
                    assert!(!value.starts_with(|c: char| c.is_ascii_digit()), "{file}: a literal binding in `{line}`");
                }
                if line.contains(" in ") && line.starts_with("layout(location =") && (file.ends_with(".vert")) {
                    let value = line.split("location =").nth(1).unwrap_or("").trim_start();
                    let varying = !line.contains("in_");
                    assert!(
                        varying || !value.starts_with(|c: char| c.is_ascii_digit()),
                        "{file}: a literal input location in `{line}`"
                    );
                }
            }
        }
    }

    #[test]
    fn every_generated_binding_location_and_map_kind_is_used_by_some_shader() {
        let words: std::collections::HashSet<&str> = super::super::shaders::EMBEDDED
            .iter()
            .flat_map(|(_, t)| t.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')))
            .collect();
        // Every binding, location, map kind and mode bit is used; a mode's alternatives need
        // not all be spelt out (`if (mode == A) … else …`).
        for name in generated_names().into_iter().filter(|n| !mode::ALL.iter().any(|(m, _)| m == n)) {
            assert!(words.contains(name.as_str()), "constants.glsl defines {name}, which no shader uses");
        }
    }
}
