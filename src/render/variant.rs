//! Shader variant keys: which optional features a material's shader is compiled with.
//!
//! Each optional feature is a field of [`VariantKey`]; a key becomes `#define`s for shaderc,
//! the set-1 layout (only the maps present), and the vertex streams the pipeline reads (the
//! tangent stream only with a normal map). Two materials with the same key share one
//! pipeline.

use ash::vk;

use crate::scene::Material;
use crate::vk::pipeline::VertexStream;

/// The set-1 binding of each map kind (mirrors `glsl/bindings.glsl`).
pub mod binding {
    /// Material factors (UBO).
    pub const MATERIAL: u32 = 0;
    /// Diffuse map.
    pub const DIFFUSE_MAP: u32 = 1;
    /// Tangent-space normal map.
    pub const NORMAL_MAP: u32 = 2;
}

/// Vertex stream locations (mirror `glsl/main.vert`).
pub mod stream {
    /// Object-space position.
    pub const POSITION: u32 = 0;
    /// Object-space normal.
    pub const NORMAL: u32 = 1;
    /// Texture coordinate.
    pub const UV: u32 = 2;
    /// MikkTSpace tangent (xyz + handedness).
    pub const TANGENT: u32 = 3;
}

/// The features one shader variant is compiled with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantKey {
    /// A diffuse map is bound.
    pub diffuse_map: bool,
    /// A tangent-space normal map is bound (needs the tangent stream).
    pub normal_map: bool,
    /// Number of directional lights the loop runs over.
    pub lights: u8,
}

impl VariantKey {
    /// The key a material needs in a scene with `lights` lights.
    pub fn for_material(m: &Material, lights: usize) -> Self {
        Self { diffuse_map: m.diffuse_map.is_some(), normal_map: m.normal_map.is_some(), lights: lights as u8 }
    }

    /// A short stable name for stats and debug labels, e.g. `main+diffuse+normal/l1`.
    pub fn name(&self) -> String {
        let mut s = String::from("main");
        if self.diffuse_map {
            s.push_str("+diffuse");
        }
        if self.normal_map {
            s.push_str("+normal");
        }
        s.push_str(&format!("/l{}", self.lights));
        s
    }

    /// The `#define`s shaderc compiles this variant with.
    pub fn defines(&self) -> Vec<(String, String)> {
        let mut d = vec![("LIGHT_COUNT".to_string(), self.lights.to_string())];
        if self.diffuse_map {
            d.push(("HAS_DIFFUSE_MAP".into(), String::new()));
        }
        if self.normal_map {
            d.push(("HAS_NORMAL_MAP".into(), String::new()));
        }
        d
    }

    /// The vertex streams the variant's vertex shader reads.
    pub fn streams(&self) -> Vec<VertexStream> {
        let mut s = vec![
            VertexStream { location: stream::POSITION, format: vk::Format::R32G32B32_SFLOAT, stride: 12 },
            VertexStream { location: stream::NORMAL, format: vk::Format::R32G32B32_SFLOAT, stride: 12 },
            VertexStream { location: stream::UV, format: vk::Format::R32G32_SFLOAT, stride: 8 },
        ];
        if self.normal_map {
            s.push(VertexStream { location: stream::TANGENT, format: vk::Format::R32G32B32A32_SFLOAT, stride: 16 });
        }
        s
    }

    /// Set-1 bindings: the material UBO plus one sampler per map present.
    pub fn material_bindings(&self) -> Vec<(u32, vk::DescriptorType, vk::ShaderStageFlags)> {
        let frag = vk::ShaderStageFlags::FRAGMENT;
        let mut b = vec![(binding::MATERIAL, vk::DescriptorType::UNIFORM_BUFFER, frag)];
        if self.diffuse_map {
            b.push((binding::DIFFUSE_MAP, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, frag));
        }
        if self.normal_map {
            b.push((binding::NORMAL_MAP, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, frag));
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_material_needs_no_tangent_stream_and_no_map_bindings() {
        let k = VariantKey::for_material(&Material::default(), 1);
        assert!(!k.streams().iter().any(|s| s.location == stream::TANGENT));
        assert_eq!(k.material_bindings().len(), 1);
        assert!(!k.defines().iter().any(|(d, _)| d.starts_with("HAS_")));
    }
}
