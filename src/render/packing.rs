//! Channel packing: a material's grey specular map carried in the alpha of its diffuse map.
//!
//! Every map a fragment reads is a filtered fetch, and on a CPU driver the fetches are most
//! of the shading: on lavapipe at 1024×768 the benchmark sphere's one diffuse fetch plus the
//! lighting took 11.7 ms against 19.9 ms with its three maps. A specular map is usually
//! grey, and a diffuse map usually opaque, so its alpha carries nothing: the specular texel
//! can ride there, and one fetch gives `k_d` and `k_s` (the peer benchmark's `full` case
//! went from 18.9 to 15.2 ms).
//!
//! **When.** Both maps are read at the same point with the same filter — same uv set and
//! transform, wrap mode and filter, same size, both sRGB with averaged mips — the specular
//! texels are grey (`r = g = b`) and the diffuse texels opaque (`a = 1`, so the alpha is no
//! opacity and the shader leaves it out). Only the specialised shaders pack (the uber-shader
//! binds every map as it is), and only while [`Scene::pack_maps`] is on.
//!
//! **What it costs in accuracy.** The alpha of an sRGB texture is linear, and Vulkan filters
//! sRGB colour after decoding it, so the packed lookup filters the same linear `k_s` values the
//! specular map's lookup would, and the mip chains average both in linear light. What changes
//! is storage: the specular texel is kept as 8-bit linear instead of 8-bit sRGB, which moves
//! each `k_s` by at most half a step, 0.5/255 (finer than sRGB's own steps above `k_s` ≈ 0.2,
//! coarser below, where a highlight is faint). `lamina bench --sweep pack-maps=on,off --error`
//! measures it against `truth`.

use std::collections::HashMap;
use std::sync::Arc;

use rayon::prelude::*;

use super::variant::Shading;
use crate::scene::{ColorSpace, MapKind, Material, MipRule, Scene, Texture, TextureMap};

/// For each material of `scene`, whether its specular map rides in its diffuse map's alpha
/// in a render with `shading`. The texel tests run once per distinct texture, in parallel.
pub(crate) fn specular_in_diffuse_alpha(scene: &Scene, shading: Shading) -> Vec<bool> {
    let pairs: Vec<Option<(&TextureMap, &TextureMap)>> = scene
        .materials
        .iter()
        .map(|m| (scene.pack_maps && shading == Shading::Specialized).then(|| same_sampling(m)).flatten())
        .collect();
    // The distinct textures to test, each with what it must be.
    let mut tests: HashMap<*const Texture, (&Texture, bool, bool)> = HashMap::new();
    for (d, s) in pairs.iter().flatten() {
        tests.entry(Arc::as_ptr(&d.texture)).or_insert((&d.texture, false, false)).1 = true;
        tests.entry(Arc::as_ptr(&s.texture)).or_insert((&s.texture, false, false)).2 = true;
    }
    let (ptrs, work): (Vec<*const Texture>, Vec<(&Texture, bool, bool)>) = tests.into_iter().unzip();
    let results: Vec<bool> =
        work.par_iter().map(|&(t, opaque, grey)| (!opaque || is_opaque(t)) && (!grey || is_grey(t))).collect();
    let passed: HashMap<*const Texture, bool> = ptrs.into_iter().zip(results).collect();
    pairs
        .iter()
        .map(|p| p.is_some_and(|(d, s)| passed[&Arc::as_ptr(&d.texture)] && passed[&Arc::as_ptr(&s.texture)]))
        .collect()
}

/// The diffuse and specular maps of `m` if they are sampled alike and stored alike: the
/// conditions that do not depend on the texels.
fn same_sampling(m: &Material) -> Option<(&TextureMap, &TextureMap)> {
    let (d, s) = (m.map(MapKind::Diffuse)?, m.map(MapKind::Specular)?);
    let (dt, st) = (&d.texture, &s.texture);
    let alike = d.uv_set == s.uv_set
        && d.transform == s.transform
        && d.wrap == s.wrap
        && d.filter == s.filter
        && (dt.width, dt.height, dt.layers) == (st.width, st.height, 1)
        && dt.color_space == ColorSpace::Srgb
        && st.color_space == ColorSpace::Srgb
        && dt.mips == MipRule::Average
        && st.mips == MipRule::Average;
    alike.then_some((d, s))
}

/// Whether every texel's alpha is 1.
fn is_opaque(t: &Texture) -> bool {
    t.rgba8.chunks_exact(4).all(|p| p[3] == 255)
}

/// Whether every texel is grey (its alpha aside).
fn is_grey(t: &Texture) -> bool {
    t.rgba8.chunks_exact(4).all(|p| p[0] == p[1] && p[1] == p[2])
}

/// The diffuse texture with the specular texture's grey, decoded to linear and rounded to
/// 8 bits, as its alpha (which an sRGB format stores linear). The two have the same size
/// ([`specular_in_diffuse_alpha`] checked).
pub(crate) fn packed_texture(diffuse: &Texture, specular: &Texture) -> Texture {
    let linear: [u8; 256] = std::array::from_fn(|c| {
        (crate::metrics::srgb_to_linear(c as f64 / 255.0) * 255.0).round().clamp(0.0, 255.0) as u8
    });
    let mut rgba8 = diffuse.rgba8.clone();
    for (d, s) in rgba8.chunks_exact_mut(4).zip(specular.rgba8.chunks_exact(4)) {
        d[3] = linear[s[0] as usize];
    }
    Texture {
        name: format!("{} + {}", diffuse.name, specular.name),
        width: diffuse.width,
        height: diffuse.height,
        layers: 1,
        rgba8,
        rgba32f: Vec::new(),
        color_space: ColorSpace::Srgb,
        mips: MipRule::Average,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Camera, Filter, UvTransform};

    fn tex(name: &str, texels: &[[u8; 4]]) -> Arc<Texture> {
        let data = texels.iter().flatten().copied().collect();
        Arc::new(Texture::new(name, texels.len() as u32, 1, data, ColorSpace::Srgb).unwrap())
    }

    fn scene_with(d: TextureMap, s: TextureMap) -> Scene {
        let mut m = Material::default();
        m.set_map(MapKind::Diffuse, Some(d));
        m.set_map(MapKind::Specular, Some(s));
        let mut scene = Scene::new("packing", Camera::looking_at(glam::Vec3::Z, glam::Vec3::ZERO));
        scene.materials.push(m);
        scene
    }

    fn diffuse() -> TextureMap {
        TextureMap::new(tex("d", &[[200, 100, 50, 255], [10, 20, 30, 255]]))
    }

    fn grey() -> TextureMap {
        TextureMap::new(tex("s", &[[40, 40, 40, 255], [255, 255, 255, 7]]))
    }

    #[test]
    fn a_grey_specular_map_packs_into_an_opaque_diffuse_map_sampled_alike() {
        let scene = scene_with(diffuse(), grey());
        assert_eq!(specular_in_diffuse_alpha(&scene, Shading::Specialized), [true]);
        for other in [Shading::Uber, Shading::Floor, Shading::Lecture] {
            assert_eq!(specular_in_diffuse_alpha(&scene, other), [false], "{other:?}");
        }
        let mut off = scene.clone();
        off.pack_maps = false;
        assert_eq!(specular_in_diffuse_alpha(&off, Shading::Specialized), [false]);
    }

    #[test]
    fn texels_or_sampling_that_differ_keep_the_maps_apart() {
        let translucent = TextureMap::new(tex("d", &[[200, 100, 50, 254], [10, 20, 30, 255]]));
        let coloured = TextureMap::new(tex("s", &[[40, 40, 41, 255], [255, 255, 255, 255]]));
        let wider = TextureMap::new(tex("s", &[[40, 40, 40, 255], [1, 1, 1, 255], [2, 2, 2, 255]]));
        let moved =
            TextureMap { transform: UvTransform { offset: glam::Vec2::new(0.5, 0.0), ..Default::default() }, ..grey() };
        let clamped = TextureMap { wrap: crate::scene::Wrap::ClampToEdge, ..grey() };
        let nearest = TextureMap { filter: Filter::Nearest, ..grey() };
        let second_set = TextureMap { uv_set: 1, ..grey() };
        for (why, d, s) in [
            ("translucent diffuse", translucent, grey()),
            ("coloured specular", diffuse(), coloured),
            ("other size", diffuse(), wider),
            ("uv transform", diffuse(), moved),
            ("wrap", diffuse(), clamped),
            ("filter", diffuse(), nearest),
            ("uv set", diffuse(), second_set),
        ] {
            assert_eq!(specular_in_diffuse_alpha(&scene_with(d, s), Shading::Specialized), [false], "{why}");
        }
    }

    #[test]
    fn the_packed_alpha_is_the_specular_grey_in_linear_light() {
        let (d, s) = (diffuse().texture, grey().texture);
        let p = packed_texture(&d, &s);
        assert_eq!((p.width, p.height, p.color_space, p.mips), (2, 1, ColorSpace::Srgb, MipRule::Average));
        // sRGB 40 is linear 0.02122 (5.41 of 255); 255 is 1.
        assert_eq!(p.rgba8, [200, 100, 50, 5, 10, 20, 30, 255]);
        // Every code: within half a step of the exact linear value.
        let all: Vec<[u8; 4]> = (0..=255u8).map(|c| [c, c, c, 255]).collect();
        let s = tex("ramp", &all);
        let d = tex("white", &vec![[255; 4]; 256]);
        for (c, t) in packed_texture(&d, &s).rgba8.chunks_exact(4).enumerate() {
            let exact = crate::metrics::srgb_to_linear(c as f64 / 255.0);
            assert!((t[3] as f64 / 255.0 - exact).abs() <= 0.5 / 255.0 + 1e-12, "code {c}");
        }
    }
}
