//! Channel packing: a material's grey maps carried in the alpha of another of its maps.
//!
//! Every map a fragment reads is a filtered fetch, and on a CPU driver the fetches are most
//! of the shading: on lavapipe at 1024×768 the benchmark sphere's one diffuse fetch plus the
//! lighting took 11.7 ms against 19.9 ms with its three maps. A specular map is usually
//! grey, a gloss map is one channel, and the alpha of an opaque diffuse map (or of any
//! specular map, whose alpha nothing reads) carries nothing: a grey map can ride there, and
//! one fetch reads both (the peer benchmark's `full` case went from 18.9 to 15.2 ms).
//!
//! **What packs where.** A grey specular map into the diffuse map's alpha; a gloss map (its
//! red channel) into the diffuse map's alpha, else into the specular map's. A diffuse alpha is
//! free where its texels are opaque or the material ignores opacity (the opaque alpha mode).
//! Host and guest must be read at the same point with the same filter — same uv set and
//! transform, wrap mode (not the border, which is opaque black) and filter, same size, 8-bit
//! with averaged mips — and the host is an sRGB colour map. Only the specialised shaders pack (the uber-shader binds every map as
//! it is), and only while [`Scene::pack_maps`] is on.
//!
//! **What it costs in accuracy.** The alpha of an sRGB texture is linear, and Vulkan filters
//! sRGB colour after decoding it, so a packed lookup filters the same linear values the
//! guest's own lookup would, and the mip chains average both linearly. A gloss texel is UNORM
//! already, so it packs exactly. A specular texel changes storage: 8-bit linear instead of
//! 8-bit sRGB, which moves each `k_s` by at most half a step, 0.5/255 (finer than sRGB's own
//! steps above `k_s` ≈ 0.2, coarser below, where a highlight is faint). `lamina bench --sweep
//! pack-maps=on,off --error` measures it against `truth`.

use std::collections::HashMap;
use std::sync::Arc;

use rayon::prelude::*;

use super::variant::Shading;
use crate::scene::{AlphaMode, ColorSpace, MapKind, Material, MipRule, Scene, Texture, TextureMap, Wrap};

/// Which of a material's maps ride in another's alpha (decided once per resident scene).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Packing {
    /// The specular map rides in the diffuse map's alpha.
    pub specular: bool,
    /// The gloss map rides in the alpha of this map (diffuse or specular).
    pub gloss: Option<MapKind>,
}

impl Packing {
    /// The map that rides in `host`'s alpha, if one does.
    pub(crate) fn guest(&self, host: MapKind) -> Option<MapKind> {
        match host {
            MapKind::Diffuse if self.specular => Some(MapKind::Specular),
            h if self.gloss == Some(h) => Some(MapKind::Gloss),
            _ => None,
        }
    }
}

/// A packing a material could have, with what each of its textures must be for it to hold.
type Candidate<'m> = (Packing, Vec<(&'m Arc<Texture>, Needs)>);

/// What a texture must be for a candidate packing to hold.
#[derive(Clone, Copy, Default)]
struct Needs {
    opaque: bool,
    grey: bool,
}

/// The packing of each material of `scene` in a render with `shading`. The texel tests run
/// once per distinct texture, in parallel.
pub(crate) fn plan(scene: &Scene, shading: Shading) -> Vec<Packing> {
    let on = scene.pack_maps && shading == Shading::Specialized;
    // Candidates first, by sampling and storage alone; the texel tests decide.
    let candidates: Vec<Vec<Candidate<'_>>> =
        scene.materials.iter().map(|m| if on { candidates(m) } else { Vec::new() }).collect();
    let mut tests: HashMap<*const Texture, (&Texture, Needs)> = HashMap::new();
    for (t, n) in candidates.iter().flatten().flat_map(|(_, needs)| needs) {
        let e = tests.entry(Arc::as_ptr(t)).or_insert((t, Needs::default()));
        e.1.opaque |= n.opaque;
        e.1.grey |= n.grey;
    }
    let (ptrs, work): (Vec<*const Texture>, Vec<(&Texture, Needs)>) = tests.into_iter().unzip();
    let results: Vec<Needs> =
        work.par_iter().map(|&(t, n)| Needs { opaque: n.opaque && is_opaque(t), grey: n.grey && is_grey(t) }).collect();
    let found: HashMap<*const Texture, Needs> = ptrs.into_iter().zip(results).collect();
    let holds = |needs: &[(&Arc<Texture>, Needs)]| {
        needs.iter().all(|(t, n)| {
            let f = found[&Arc::as_ptr(t)];
            (!n.opaque || f.opaque) && (!n.grey || f.grey)
        })
    };
    // Each material's best candidate that holds: they come best first.
    candidates.iter().map(|c| c.iter().find(|(_, needs)| holds(needs)).map_or_else(Packing::default, |c| c.0)).collect()
}

/// The packings `m` could have, best first (the most fetches saved), each with what its
/// textures must be.
fn candidates(m: &Material) -> Vec<Candidate<'_>> {
    let map = |k| m.map(k);
    let (d, s, g) = (map(MapKind::Diffuse), map(MapKind::Specular), map(MapKind::Gloss));
    // The diffuse alpha is free where its texels are opaque, or where the material ignores
    // its opacity anyway (the opaque alpha mode: no test, no blend, and its shadow pass has
    // no fragment shader).
    let opaque = Needs { opaque: m.alpha_mode != AlphaMode::Opaque, grey: false };
    let grey = Needs { opaque: false, grey: true };
    let mut out = Vec::new();
    // Each saves one fetch (a diffuse alpha holds one guest, and a specular map in it can no
    // longer host the gloss), so the exact ones come first: a gloss texel is UNORM already.
    if let Some(g) = g {
        if let Some(d) = d.filter(|d| alike(d, g, ColorSpace::Linear)) {
            out.push((Packing { specular: false, gloss: Some(MapKind::Diffuse) }, vec![(&d.texture, opaque)]));
        }
        // A specular map's alpha is never read: nothing to test.
        if s.is_some_and(|s| alike(s, g, ColorSpace::Linear)) {
            out.push((Packing { specular: false, gloss: Some(MapKind::Specular) }, Vec::new()));
        }
    }
    if let (Some(d), Some(s)) = (d, s) {
        if alike(d, s, ColorSpace::Srgb) {
            out.push((Packing { specular: true, gloss: None }, vec![(&d.texture, opaque), (&s.texture, grey)]));
        }
    }
    out
}

/// Whether `guest` (stored in `guest_space`) can ride in the alpha of `host`, an sRGB colour
/// map, by how the two are sampled and stored: the conditions that do not depend on the texels.
/// Not with the border wrap: the border is opaque black, so a packed guest would read 1 there
/// (its alpha) where on its own it reads 0.
fn alike(host: &TextureMap, guest: &TextureMap, guest_space: ColorSpace) -> bool {
    let (h, g) = (&host.texture, &guest.texture);
    host.uv_set == guest.uv_set
        && host.transform == guest.transform
        && host.wrap == guest.wrap
        && host.wrap != Wrap::ClampToBorder
        && host.filter == guest.filter
        && (h.width, h.height, h.layers) == (g.width, g.height, 1)
        && h.color_space == ColorSpace::Srgb
        && g.color_space == guest_space
        && h.mips == MipRule::Average
        && g.mips == MipRule::Average
}

/// Whether every texel's alpha is 1.
fn is_opaque(t: &Texture) -> bool {
    t.rgba8.chunks_exact(4).all(|p| p[3] == 255)
}

/// Whether every texel is grey (its alpha aside).
fn is_grey(t: &Texture) -> bool {
    t.rgba8.chunks_exact(4).all(|p| p[0] == p[1] && p[1] == p[2])
}

/// `host` with `guest`'s red channel as its alpha (which an sRGB format stores linear): an
/// sRGB guest (a specular map) decoded to linear and rounded to 8 bits, a UNORM guest (a
/// gloss map) as it is. The two have the same size ([`plan`] checked).
pub(crate) fn packed_texture(host: &Texture, guest: &Texture) -> Texture {
    let alpha: [u8; 256] = std::array::from_fn(|c| match guest.color_space {
        ColorSpace::Srgb => (crate::metrics::srgb_to_linear(c as f64 / 255.0) * 255.0).round().clamp(0.0, 255.0) as u8,
        _ => c as u8,
    });
    let mut rgba8 = host.rgba8.clone();
    for (h, g) in rgba8.chunks_exact_mut(4).zip(guest.rgba8.chunks_exact(4)) {
        h[3] = alpha[g[0] as usize];
    }
    Texture {
        name: format!("{} + {}", host.name, guest.name),
        width: host.width,
        height: host.height,
        layers: 1,
        rgba8,
        rgba32f: Vec::new(),
        color_space: ColorSpace::Srgb,
        mips: MipRule::Average,
        unorm16: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Camera, Filter, UvTransform};

    fn tex(name: &str, texels: &[[u8; 4]], cs: ColorSpace) -> Arc<Texture> {
        let data = texels.iter().flatten().copied().collect();
        Arc::new(Texture::new(name, texels.len() as u32, 1, data, cs).unwrap())
    }

    /// A scene of one alpha-tested material (its diffuse alpha is an opacity) with `maps`.
    fn scene_with(maps: &[(MapKind, TextureMap)]) -> Scene {
        scene_of(maps, AlphaMode::Mask { cutoff: 0.5 })
    }

    fn scene_of(maps: &[(MapKind, TextureMap)], alpha_mode: AlphaMode) -> Scene {
        let mut m = Material { alpha_mode, ..Material::default() };
        for (k, map) in maps {
            m.set_map(*k, Some(map.clone()));
        }
        let mut scene = Scene::new("packing", Camera::looking_at(glam::Vec3::Z, glam::Vec3::ZERO));
        scene.materials.push(m);
        scene
    }

    fn diffuse() -> TextureMap {
        TextureMap::new(tex("d", &[[200, 100, 50, 255], [10, 20, 30, 255]], ColorSpace::Srgb))
    }

    fn translucent() -> TextureMap {
        TextureMap::new(tex("d", &[[200, 100, 50, 254], [10, 20, 30, 255]], ColorSpace::Srgb))
    }

    fn grey() -> TextureMap {
        TextureMap::new(tex("s", &[[40, 40, 40, 255], [255, 255, 255, 7]], ColorSpace::Srgb))
    }

    fn coloured() -> TextureMap {
        TextureMap::new(tex("s", &[[40, 40, 41, 255], [255, 255, 255, 255]], ColorSpace::Srgb))
    }

    fn gloss() -> TextureMap {
        TextureMap::new(tex("g", &[[17, 0, 0, 255], [230, 9, 9, 255]], ColorSpace::Linear))
    }

    const NONE: Packing = Packing { specular: false, gloss: None };
    const SPECULAR: Packing = Packing { specular: true, gloss: None };
    const GLOSS_IN_DIFFUSE: Packing = Packing { specular: false, gloss: Some(MapKind::Diffuse) };
    const GLOSS_IN_SPECULAR: Packing = Packing { specular: false, gloss: Some(MapKind::Specular) };

    fn plan_of(maps: &[(MapKind, TextureMap)]) -> Packing {
        plan(&scene_with(maps), Shading::Specialized)[0]
    }

    #[test]
    fn a_grey_specular_map_packs_into_an_opaque_diffuse_map_sampled_alike() {
        let scene = scene_with(&[(MapKind::Diffuse, diffuse()), (MapKind::Specular, grey())]);
        assert_eq!(plan(&scene, Shading::Specialized), [SPECULAR]);
        assert_eq!(SPECULAR.guest(MapKind::Diffuse), Some(MapKind::Specular));
        for other in [Shading::Uber, Shading::Floor, Shading::Lecture] {
            assert_eq!(plan(&scene, other), [NONE], "{other:?}");
        }
        let mut off = scene.clone();
        off.pack_maps = false;
        assert_eq!(plan(&off, Shading::Specialized), [NONE]);
    }

    #[test]
    fn a_gloss_map_packs_into_the_diffuse_alpha_else_the_specular_alpha() {
        use MapKind::{Diffuse, Gloss, Specular};
        assert_eq!(plan_of(&[(Diffuse, diffuse()), (Gloss, gloss())]), GLOSS_IN_DIFFUSE);
        // The exact packing first, though the specular map is grey.
        assert_eq!(plan_of(&[(Diffuse, diffuse()), (Specular, grey()), (Gloss, gloss())]), GLOSS_IN_DIFFUSE);
        // A translucent diffuse map keeps its alpha; a specular map's alpha is free, grey or not.
        assert_eq!(plan_of(&[(Diffuse, translucent()), (Specular, coloured()), (Gloss, gloss())]), GLOSS_IN_SPECULAR);
        assert_eq!(plan_of(&[(Specular, coloured()), (Gloss, gloss())]), GLOSS_IN_SPECULAR);
        assert_eq!(GLOSS_IN_SPECULAR.guest(Specular), Some(Gloss));
        assert_eq!(GLOSS_IN_SPECULAR.guest(Diffuse), None);
        // Sampled differently from both: nothing packs.
        let clamped = gloss().wrap(Wrap::ClampToEdge);
        assert_eq!(plan_of(&[(Diffuse, diffuse()), (Specular, coloured()), (Gloss, clamped)]), NONE);
        // The gloss map alike only to the translucent diffuse map: the grey specular cannot pack
        // either (the diffuse alpha is an opacity).
        assert_eq!(plan_of(&[(Diffuse, translucent()), (Gloss, gloss())]), NONE);
        // Unless the material ignores its opacity; or the diffuse alpha is an opacity blended.
        let opaque = scene_of(&[(Diffuse, translucent()), (Gloss, gloss())], AlphaMode::Opaque);
        assert_eq!(plan(&opaque, Shading::Specialized), [GLOSS_IN_DIFFUSE]);
        let blend = scene_of(&[(Diffuse, translucent()), (Gloss, gloss())], AlphaMode::Blend);
        assert_eq!(plan(&blend, Shading::Specialized), [NONE]);
        let opaque = scene_of(&[(Diffuse, translucent()), (Specular, grey())], AlphaMode::Opaque);
        assert_eq!(plan(&opaque, Shading::Specialized), [SPECULAR]);
    }

    #[test]
    fn texels_or_sampling_that_differ_keep_the_maps_apart() {
        let wider = TextureMap::new(tex("s", &[[40, 40, 40, 255], [1, 1, 1, 255], [2, 2, 2, 255]], ColorSpace::Srgb));
        let moved =
            TextureMap { transform: UvTransform { offset: glam::Vec2::new(0.5, 0.0), ..Default::default() }, ..grey() };
        let clamped = grey().wrap(Wrap::ClampToEdge);
        let border = |m: TextureMap| m.wrap(Wrap::ClampToBorder);
        assert_eq!(plan_of(&[(MapKind::Diffuse, border(diffuse())), (MapKind::Specular, border(grey()))]), NONE);
        assert_eq!(plan_of(&[(MapKind::Diffuse, border(diffuse())), (MapKind::Gloss, border(gloss()))]), NONE);
        assert_eq!(plan_of(&[(MapKind::Specular, border(grey())), (MapKind::Gloss, border(gloss()))]), NONE);
        let nearest = grey().filter(Filter::Nearest);
        let second_set = TextureMap { uv_set: 1, ..grey() };
        for (why, d, s) in [
            ("translucent diffuse", translucent(), grey()),
            ("coloured specular", diffuse(), coloured()),
            ("other size", diffuse(), wider),
            ("uv transform", diffuse(), moved),
            ("wrap", diffuse(), clamped),
            ("filter", diffuse(), nearest),
            ("uv set", diffuse(), second_set),
        ] {
            assert_eq!(plan_of(&[(MapKind::Diffuse, d), (MapKind::Specular, s)]), NONE, "{why}");
        }
    }

    #[test]
    fn the_packed_alpha_is_the_specular_grey_in_linear_light_and_the_gloss_as_it_is() {
        let (d, s) = (diffuse().texture, grey().texture);
        let p = packed_texture(&d, &s);
        assert_eq!((p.width, p.height, p.color_space, p.mips), (2, 1, ColorSpace::Srgb, MipRule::Average));
        // sRGB 40 is linear 0.02122 (5.41 of 255); 255 is 1.
        assert_eq!(p.rgba8, [200, 100, 50, 5, 10, 20, 30, 255]);
        assert_eq!(packed_texture(&d, &gloss().texture).rgba8, [200, 100, 50, 17, 10, 20, 30, 230]);
        // Every code: within half a step of the exact linear value.
        let all: Vec<[u8; 4]> = (0..=255u8).map(|c| [c, c, c, 255]).collect();
        let s = tex("ramp", &all, ColorSpace::Srgb);
        let d = tex("white", &vec![[255; 4]; 256], ColorSpace::Srgb);
        for (c, t) in packed_texture(&d, &s).rgba8.chunks_exact(4).enumerate() {
            let exact = crate::metrics::srgb_to_linear(c as f64 / 255.0);
            assert!((t[3] as f64 / 255.0 - exact).abs() <= 0.5 / 255.0 + 1e-12, "code {c}");
        }
    }
}
