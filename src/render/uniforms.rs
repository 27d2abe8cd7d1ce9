//! CPU-side images of the std140 / std430 blocks in `glsl/bindings.glsl`.
//!
//! Written as flat `f32`/`u32` words so the byte layout is explicit and checked by size tests,
//! instead of relying on `#[repr(C)]` padding rules matching std140.
//!
//! # Camera-relative positions
//!
//! The GPU never sees a world position: every position it gets (object transforms, light
//! positions) is relative to the eye, composed in f64 here, so the eye is the origin of the
//! space the shaders light in. Float spacing is then finest where the pixels are, whatever
//! the distance of the scene from the world's origin, and the view vector of a fragment is
//! simply `-position` (no uniform read, no subtraction).

use glam::{DMat4, DVec3, Mat3, Mat4, Vec3};

use super::constants::mode_bits;
use super::shadow::SlotUniform;
use crate::scene::{AlphaMode, EnvironmentMode, Light, MAX_LIGHTS, MapKind, Material, NormalEncoding, Scene};

/// Bytes of one `Light` (6 vec4).
const LIGHT_SIZE: usize = 6 * 16;
/// Size of `FrameUniforms`: 2 mat4 + 2 vec4 + MAX_LIGHTS lights + the view axis + the viewport
/// + one shadow slot per light.
pub const FRAME_UNIFORMS_SIZE: usize =
    2 * 64 + 2 * 16 + MAX_LIGHTS * LIGHT_SIZE + 2 * 16 + MAX_LIGHTS * super::shadow::SLOT_UNIFORM_SIZE;
/// Size of `MaterialUniforms`: 8 vec4 + one 2-vec4 uv transform per map kind.
pub const MATERIAL_UNIFORMS_SIZE: usize = 8 * 16 + MapKind::COUNT * 32;
/// Size of one element of the per-instance object stream: 2 column-major mat4 (model, and
/// normal matrix with the mirror sign in [3][3]).
pub const OBJECT_TRANSFORM_SIZE: usize = 2 * 64;

/// Little-endian words written in block order.
#[derive(Default)]
struct Words(Vec<u8>);

impl Words {
    fn f(&mut self, v: &[f32]) -> &mut Self {
        self.0.extend(v.iter().flat_map(|f| f.to_le_bytes()));
        self
    }
    fn u(&mut self, v: &[u32]) -> &mut Self {
        self.0.extend(v.iter().flat_map(|f| f.to_le_bytes()));
        self
    }
    fn v4(&mut self, v: Vec3, w: f32) -> &mut Self {
        self.f(&[v.x, v.y, v.z, w])
    }
    fn mat(&mut self, m: &Mat4) -> &mut Self {
        self.f(&m.to_cols_array())
    }
}

/// The scene's lights in packing order: directional, then point, then spot.
pub fn packed_lights(scene: &Scene) -> Vec<Light> {
    let mut lights = scene.lights.clone();
    lights.sort_by_key(Light::kind_index);
    lights
}

fn light_words(w: &mut Words, light: &Light, eye: DVec3) {
    let zero = Vec3::ZERO;
    let relative = |p: DVec3| (p - eye).as_vec3();
    let (position, direction, diffuse, specular, att, cone) = match *light {
        Light::Directional { direction, diffuse, specular, .. } => {
            (zero, direction.normalize_or_zero(), diffuse, specular, Vec3::X, [1.0, 1.0])
        }
        Light::Point { position, diffuse, specular, attenuation, .. } => {
            (relative(position), zero, diffuse, specular, attenuation, [1.0, 1.0])
        }
        Light::Spot { position, direction, diffuse, specular, attenuation, inner, outer, .. } => {
            let cone = [inner.cos(), outer.cos()];
            (relative(position), direction.normalize_or_zero(), diffuse, specular, attenuation, cone)
        }
    };
    w.v4(position, 1.0).v4(direction, 0.0).v4(diffuse, 0.0).v4(specular, 0.0).v4(att, 0.0);
    w.f(&[cone[0], cone[1], 0.0, 0.0]);
}

/// The eye, in f64: the origin of the space the GPU sees.
pub fn eye(scene: &Scene) -> DVec3 {
    scene.camera.eye
}

/// The view rotation (the view matrix without its translation): eye-relative → view space.
pub(crate) fn view_rotation(scene: &Scene) -> Mat4 {
    Mat4::from_mat3(Mat3::from_mat4(scene.camera.view_f64().as_mat4()))
}

/// `FrameUniforms` for `scene` seen on a target of `extent` pixels, with its lights' shadow
/// maps `shadows` (by packed slot).
pub(crate) fn frame_uniforms(scene: &Scene, extent: [u32; 2], shadows: &[SlotUniform; MAX_LIGHTS]) -> Vec<u8> {
    let aspect = extent[0] as f32 / extent[1] as f32;
    let view_proj = scene.camera.projection(aspect) * view_rotation(scene);
    let mut w = Words::default();
    w.mat(&view_proj).mat(&view_proj.inverse());
    w.v4(scene.ambient_light, 0.0);
    let counts = super::variant::light_counts(scene);
    w.u(&[counts[0] as u32, counts[1] as u32, counts[2] as u32, scene.lights.len() as u32]);
    let lights = packed_lights(scene);
    let eye = eye(scene);
    for i in 0..MAX_LIGHTS {
        match lights.get(i) {
            Some(l) => light_words(&mut w, l, eye),
            None => {
                w.f(&[0.0; LIGHT_SIZE / 4]);
            }
        }
    }
    let c = &scene.camera;
    w.v4(c.forward(), 0.0);
    w.f(&[extent[0] as f32, extent[1] as f32, 0.0, 0.0]);
    for s in shadows {
        s.write(&mut w.0);
    }
    w.0
}

/// The mode bits of `flags.y`, read by the uber-shader (the layout is [`mode_bits`]).
pub fn mode_bits(m: &Material) -> u32 {
    use super::variant::{alpha_mode, bump_mode, env_mode, specular_mode};
    u32::from(bump_mode(m)) << mode_bits::BUMP_SHIFT
        | u32::from(specular_mode(m)) << mode_bits::SPECULAR_SHIFT
        | u32::from(alpha_mode(m)) << mode_bits::ALPHA_SHIFT
        | u32::from(env_mode(m)) << mode_bits::ENV_SHIFT
        | u32::from(m.normal_green_down) << mode_bits::GREEN_DOWN_BIT
        | u32::from(m.normal_encoding == NormalEncoding::Xy) << mode_bits::TWO_CHANNEL_BIT
        | u32::from(m.normal_encoding == NormalEncoding::Octahedral) << mode_bits::OCTAHEDRAL_BIT
        | u32::from(super::variant::specular_aa(m)) << mode_bits::SPECULAR_AA_BIT
        | u32::from(super::variant::parallax_mode(m)) << mode_bits::PARALLAX_SHIFT
        | u32::from(m.parallax().is_some_and(|p| p.self_shadow)) << mode_bits::PARALLAX_SHADOW_BIT
        | u32::from(m.parallax().is_some_and(|p| p.clip)) << mode_bits::PARALLAX_CLIP_BIT
}

/// `MaterialUniforms` for `m`, whose maps of bits `smooth_texels` have their texel edges
/// anti-aliased (`flags.z`, which the uber-shader reads; [`super::variant::smooth_texels`]).
pub fn material_uniforms(m: &Material, smooth_texels: u16) -> Vec<u8> {
    let cutoff = if let AlphaMode::Mask { cutoff } = m.alpha_mode { cutoff } else { 0.0 };
    let strength = match m.environment {
        Some(EnvironmentMode::Reflect { strength } | EnvironmentMode::Refract { strength }) => strength,
        None => 0.0,
    };
    let map_bits = MapKind::ALL.iter().filter(|k| m.map(**k).is_some()).fold(0u32, |b, k| b | 1 << *k as u32);
    let mut w = Words::default();
    w.v4(m.diffuse_color, m.opacity).v4(m.specular_color, m.shininess).v4(m.ambient_color, m.ior);
    // A depth map (bright = deep) is a height map read as 1 − texel: height = z + w · texel,
    // and its slopes (the bump term) change sign.
    let depth = m.map(MapKind::Bump).is_some_and(|b| b.depth);
    let (h0, h1) = if depth { (1.0, -1.0) } else { (0.0, 1.0) };
    w.v4(m.emission_color, cutoff).f(&[m.bump_scale * h1, strength, h0, h1]);
    let p = m.parallax().copied().unwrap_or_default();
    w.f(&[p.scale, p.min_layers as f32, p.max_layers as f32, p.refine as f32]);
    let d = m.displacement().copied().unwrap_or_default();
    w.f(&[d.scale, d.max_level as f32, d.edge_px, 0.0]);
    w.u(&[map_bits, mode_bits(m), u32::from(smooth_texels), 0]);
    for k in MapKind::ALL {
        let (t, set) = m.map(k).map_or((Default::default(), 0), |map| (map.transform, map.uv_set));
        let t: crate::scene::UvTransform = t;
        let (sin, cos) = t.rotation.sin_cos();
        w.f(&[t.scale.x, t.scale.y, t.offset.x, t.offset.y, cos, sin, set as f32, 0.0]);
    }
    w.0
}

/// Appends one `ObjectTransform` for `model` seen from `eye` to `out`: the model matrix relative to the eye
/// (composed in f64, so a scene far from the origin keeps its precision), and the normal
/// matrix — the inverse-transpose of the upper 3×3, so normals stay perpendicular under
/// non-uniform scale — whose last element is the mirror sign (−1 when the transform has a
/// negative determinant, flipping the tangent frame's handedness) and whose `[3][0]` is 1
/// when the object receives shadows.
pub fn push_object_transform(out: &mut Vec<u8>, model: &DMat4, eye: DVec3, receives_shadows: bool) {
    let relative = (DMat4::from_translation(-eye) * *model).as_mat4();
    let m3 = Mat3::from_mat4(model.as_mat4());
    let mut normal = Mat4::from_mat3(m3.inverse().transpose());
    normal.w_axis.w = if m3.determinant() < 0.0 { -1.0 } else { 1.0 };
    normal.w_axis.x = if receives_shadows { 1.0 } else { 0.0 };
    for m in [relative, normal] {
        out.extend(m.to_cols_array().iter().flat_map(|f| f.to_le_bytes()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_sizes_match_the_glsl_layout() {
        let scene = crate::scene::builtin::build("showcase").unwrap();
        let slots = [SlotUniform::default(); MAX_LIGHTS];
        assert_eq!(frame_uniforms(&scene, [64, 64], &slots).len(), FRAME_UNIFORMS_SIZE);
        assert_eq!(material_uniforms(&Material::default(), 0).len(), MATERIAL_UNIFORMS_SIZE);
        let mut t = Vec::new();
        push_object_transform(&mut t, &DMat4::IDENTITY, DVec3::ZERO, true);
        assert_eq!(t.len(), OBJECT_TRANSFORM_SIZE);
    }
}
