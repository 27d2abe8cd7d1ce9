//! CPU-side images of the std140 / std430 blocks in `glsl/bindings.glsl`.
//!
//! Written as flat `f32` arrays so the byte layout is explicit and checked by size tests,
//! instead of relying on `#[repr(C)]` padding rules matching std140.

use glam::{Mat4, Vec3};

use crate::scene::{Light, MAX_LIGHTS, Material, Scene};

/// Size of `FrameUniforms` in bytes: 2 mat4 + 2 vec4 + MAX_LIGHTS × 3 vec4.
pub const FRAME_UNIFORMS_SIZE: usize = (16 * 2 + 4 * 2 + MAX_LIGHTS * 12) * 4;
/// Size of `MaterialUniforms` in bytes: 3 vec4.
pub const MATERIAL_UNIFORMS_SIZE: usize = 12 * 4;
/// Size of the push-constant block: 2 mat4.
pub const DRAW_CONSTANTS_SIZE: usize = 32 * 4;

fn bytes(floats: &[f32]) -> Vec<u8> {
    floats.iter().flat_map(|f| f.to_le_bytes()).collect()
}

fn vec4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

/// `FrameUniforms` for `scene` seen at `aspect`.
pub fn frame_uniforms(scene: &Scene, aspect: f32) -> Vec<u8> {
    let mut f = Vec::with_capacity(FRAME_UNIFORMS_SIZE / 4);
    f.extend_from_slice(&scene.camera.view().to_cols_array());
    f.extend_from_slice(&scene.camera.projection(aspect).to_cols_array());
    f.extend_from_slice(&vec4(scene.camera.eye, 1.0));
    f.extend_from_slice(&vec4(scene.ambient_light, 0.0));
    for i in 0..MAX_LIGHTS {
        match scene.lights.get(i) {
            Some(Light::Directional { direction, diffuse, specular }) => {
                f.extend_from_slice(&vec4(direction.normalize_or_zero(), 0.0));
                f.extend_from_slice(&vec4(*diffuse, 0.0));
                f.extend_from_slice(&vec4(*specular, 0.0));
            }
            None => f.extend_from_slice(&[0.0; 12]),
        }
    }
    bytes(&f)
}

/// `MaterialUniforms` for `m`.
pub fn material_uniforms(m: &Material) -> Vec<u8> {
    let mut f = Vec::with_capacity(12);
    f.extend_from_slice(&vec4(m.diffuse_color, 1.0));
    f.extend_from_slice(&vec4(m.specular_color, m.shininess));
    f.extend_from_slice(&vec4(m.ambient_color, 1.0));
    bytes(&f)
}

/// `DrawConstants` for an object with `model` transform. The normal matrix is the
/// inverse-transpose of the upper 3×3, so normals stay perpendicular under non-uniform scale.
pub fn draw_constants(model: &Mat4) -> Vec<u8> {
    let normal = Mat4::from_mat3(glam::Mat3::from_mat4(*model).inverse().transpose());
    let mut f = Vec::with_capacity(32);
    f.extend_from_slice(&model.to_cols_array());
    f.extend_from_slice(&normal.to_cols_array());
    bytes(&f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_sizes_match_the_glsl_layout() {
        let scene = crate::scene::builtin::build("showcase").unwrap();
        assert_eq!(frame_uniforms(&scene, 1.0).len(), FRAME_UNIFORMS_SIZE);
        assert_eq!(material_uniforms(&Material::default()).len(), MATERIAL_UNIFORMS_SIZE);
        assert_eq!(draw_constants(&Mat4::IDENTITY).len(), DRAW_CONSTANTS_SIZE);
    }
}
