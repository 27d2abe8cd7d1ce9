//! Shader variant keys: which optional features a material's shader is compiled with.
//!
//! Every optional feature is a field of [`VariantKey`]: each map kind, the normal-map
//! conventions, bump mode, specular model, alpha mode, environment mode and the number of
//! lights of each type. A key becomes `#define`s for shaderc, the set-1 layout (only the maps
//! present), the vertex streams the pipeline reads (tangents only when a map needs them, the
//! second uv set only when a map reads it) and the pipeline's blend state. Materials with
//! equal keys share one pipeline.

use ash::vk;

use super::constants::{mode, set1};
use super::packing::Packing;
use super::uniforms::OBJECT_TRANSFORM_SIZE;
use crate::scene::{
    AlphaMode, BumpMode, EnvironmentMode, Filter, Light, MAX_LIGHTS, MapKind, Material, ParallaxMode, Scene,
    ShadowFilter, SpecularModel, UvTransform,
};
use crate::vk::descriptor::{Binding, BindingKind};
use crate::vk::pipeline::VertexStream;

pub(crate) use super::constants::stream;

/// Which shader family a draw uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub enum Shading {
    /// Specialised variants: only the features each material uses (the default).
    #[default]
    Specialized,
    /// One uber-shader with every feature compiled in, switched by uniforms.
    Uber,
    /// The lecture's tangent-space bump shader (diffuse + normal maps, directional lights).
    Lecture,
    /// The benchmark floor: same geometry and passes, one texture fetch, no lighting.
    Floor,
}

impl Shading {
    /// Parses `specialized`, `uber`, `lecture` or `floor`.
    pub fn parse(s: &str) -> crate::Result<Self> {
        match s {
            "specialized" | "specialised" => Ok(Shading::Specialized),
            "uber" => Ok(Shading::Uber),
            "lecture" => Ok(Shading::Lecture),
            "floor" => Ok(Shading::Floor),
            _ => Err(crate::Error::invalid("shading", format!("`{s}`; expected specialized, uber, lecture or floor"))),
        }
    }
}

/// The features one shader variant is compiled with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantKey {
    /// Shader family.
    pub shading: Shading,
    /// Bit `k` set: the map of `MapKind` discriminant `k` is bound.
    pub maps: u16,
    /// Bit `k` set: map `k` reads uv set 0 through the identity transform, so its lookup is
    /// the interpolated uv itself (no uniform reads, no arithmetic, one uv for every such
    /// map, which lets the driver share their derivatives).
    pub plain_uv: u16,
    /// Bit `k` set: map `k` is nearest-filtered with its texel edges anti-aliased
    /// ([`smooth_texels`]): bilinear at level 0, at a uv moved so that two texels blend only
    /// across the pixel's footprint of their edge (`SMOOTH_TEXEL_MASK`). The uber-shader reads
    /// the same bits from `material.flags.z`.
    pub smooth_texels: u16,
    /// Some map reads uv set 1 (the second uv stream is bound).
    pub uv1: bool,
    /// The material reflects specular light (a non-zero factor or a specular map); without
    /// it the specular term is not computed at all.
    pub specular_term: bool,
    /// Which maps ride in another's alpha (`render::packing`): a guest's bit is not in `maps`,
    /// and a diffuse alpha holding one is not an opacity (`SPECULAR_IN_DIFFUSE_ALPHA`,
    /// `GLOSS_IN_ALPHA`).
    pub packing: Packing,
    /// The material emits (a non-zero factor); without it `k_e` is not read.
    pub emission: bool,
    /// Bits 0, 1, 2: the diffuse, specular, ambient colour factor is exactly 1, so the shader
    /// uses the constant instead of reading it.
    pub unit_factors: u8,
    /// Tangents are read (normal map, or texel-difference bump).
    pub tangents: bool,
    /// DirectX-style normal map.
    pub green_down: bool,
    /// Normal-map encoding: 0 xyz, 1 xy with z rebuilt, 2 octahedral (`NORMAL_ENCODING`).
    pub normal_encoding: u8,
    /// Specular anti-aliasing (Toksvig) from the normal map's spread (`SPECULAR_AA`): only
    /// where it can change something (a normal map and a specular term).
    pub specular_aa: bool,
    /// 0 texel differences, 1 surface gradient.
    pub bump_mode: u8,
    /// 0 Phong, 1 Blinn-Phong.
    pub specular: u8,
    /// 0 opaque, 1 mask, 2 blend.
    pub alpha: u8,
    /// 0 none, 1 reflect, 2 refract.
    pub env: u8,
    /// The scene has an environment map bound in set 0.
    pub has_environment: bool,
    /// Directional, point and spot light counts.
    pub lights: [u8; 3],
    /// No back-face culling (pipeline state).
    pub double_sided: bool,
    /// Parallax mode (`mode::PARALLAX_*`; `PARALLAX_NONE` without).
    pub parallax: u8,
    /// Parallax self-shadowing.
    pub parallax_shadow: bool,
    /// Parallax uv clipping (discard outside [0, 1]²).
    pub parallax_clip: bool,
    /// Displacement mapping: the pipeline has the tessellation stages (pipeline state, so
    /// the uber-shader keys it too).
    pub displacement: bool,
    /// Per packed light slot: its shadow filter (`mode::SHADOW_*`, low 4 bits) and its map's
    /// layer count less one (high 4 bits: cascades, 1 for a spot light, 6 for a cube);
    /// `SHADOW_NONE` (0) for lights without a shadow map. Only the filters used are compiled,
    /// and the layer count is a constant so the shader indexes its matrices statically (a
    /// per-pixel index into a uniform array is a per-lane gather on lavapipe).
    pub shadows: [u8; MAX_LIGHTS],
    /// The ambient light and every light reach the fragment shader as flat varyings written
    /// by the vertex shader (`FLAT_LIGHTS`, slots in `glsl/bindings.glsl`), not as uniform
    /// reads. llvmpipe reads each uniform a fragment shader loads lane by lane, bounds-checked
    /// (its fragment shaders may run with lane 0 inactive, so it never takes the scalar path
    /// there): about twenty instructions per component for every eight pixels, where a flat
    /// input is one broadcast. Only on CPU devices, and only for materials drawn with few
    /// triangles ([`FLAT_LIGHTS_MAX_TRIANGLES`]): the vertex shader then writes 12 or more
    /// components a vertex, which costs more than it saves once triangles shrink to a few
    /// pixels; and only while the slots fit the device's varyings ([`flat_light_slots`]).
    pub flat_lights: bool,
    /// With `flat_lights`, the uniforms of every cascaded directional shadow map (each
    /// cascade's projection, the texel sizes, biases and splits, and the camera's forward
    /// axis) come as flat varyings too (`FLAT_SHADOWS`), where the slots fit
    /// ([`VariantKey::flat_shadow_slots`]). Picking a cascade reads every cascade's matrix,
    /// twice where two blend: over a hundred uniform components a pixel with four cascades,
    /// and passing them flat makes `shadow-cascades` 25 % faster. A single layer or a cube reads
    /// a few dozen, which save less than the setup of more inputs costs: llvmpipe compiles its
    /// triangle-setup code for the inputs at the first draw, uncached (flat shadows on
    /// `showcase`'s one-layer map: no faster, 13 ms more to the first frame).
    pub flat_shadows: bool,
}

/// The most triangles (all objects of a material together) for which a material's variant
/// takes the lights as flat varyings on a CPU device ([`VariantKey::flat_lights`]). Measured
/// on lavapipe: the 3,968-triangle benchmark sphere at 1024x768 (about 100 pixels a
/// triangle) renders 13 % faster with them; the million-triangle sphere (under a pixel a
/// triangle) 8 % slower.
pub(crate) const FLAT_LIGHTS_MAX_TRIANGLES: usize = 16_384;

/// The flat slots (vec4 locations, from location 9) the lights take with `counts`
/// (directional, point, spot): 3 a directional or point light, 5 a spot light, and one for the
/// ambient light when there is no directional light to carry it (`glsl/bindings.glsl`).
pub(crate) fn flat_light_slots(counts: [u8; 3]) -> usize {
    let [d, p, s] = counts.map(usize::from);
    3 * d + 3 * p + 5 * s + usize::from(d == 0)
}

/// The first flat slot's location: `main.vert` writes locations 0 to 8 before them.
pub(crate) const FLAT_LIGHTS_LOCATION: usize = 9;

/// The format of the unit-vector streams: normals, and tangents with their handedness in
/// `w` (±1, exact). 8 bytes where floats take 12 and 16: a vertex of position, normal, uv and
/// tangent goes from 48 to 32 bytes. A component is within 1/65534 of the unit vector's
/// (about 0.002° of direction), far below what shading resolves; llvmpipe's vertex fetch is a
/// gather per attribute and vertex, and the million-triangle benchmark sphere's frame went
/// from 102.0 to 99.1 ms with it (1024×768, medians of 6 interleaved rounds; 105.2 to 98.5
/// in an earlier batch of 4).
pub(crate) const UNIT_FORMAT: vk::Format = vk::Format::R16G16B16A16_SNORM;

/// The shadow-filter mode value of `f`.
pub(crate) fn shadow_mode(f: ShadowFilter) -> u8 {
    match f {
        ShadowFilter::Hardware => mode::SHADOW_HARDWARE,
        ShadowFilter::Pcf3 => mode::SHADOW_PCF3,
        ShadowFilter::Pcf5 => mode::SHADOW_PCF5,
        ShadowFilter::Pcf7 => mode::SHADOW_PCF7,
        ShadowFilter::Poisson => mode::SHADOW_POISSON,
    }
}

/// The shadow filter of each packed light slot (`SHADOW_NONE` where a light casts none).
pub(crate) fn shadow_modes(scene: &Scene) -> [u8; MAX_LIGHTS] {
    let mut out = [mode::SHADOW_NONE; MAX_LIGHTS];
    for (slot, light, shadow) in super::shadow::casting_slots(scene) {
        let layers = match light {
            Light::Directional { .. } => shadow.cascades.clamp(1, 4) as u8,
            Light::Spot { .. } => 1,
            Light::Point { .. } => 6,
        };
        out[slot] = shadow_mode(shadow.filter) | (layers - 1) << 4;
    }
    out
}

/// Which of `m`'s diffuse, specular and ambient factors are exactly 1 (bits 0, 1, 2).
pub(crate) fn unit_factors(m: &Material) -> u8 {
    let one = |c: glam::Vec3| c == glam::Vec3::ONE;
    u8::from(one(m.diffuse_color)) | u8::from(one(m.specular_color)) << 1 | u8::from(one(m.ambient_color)) << 2
}

/// The parallax mode value of `m` (see [`mode`]).
pub(crate) fn parallax_mode(m: &Material) -> u8 {
    match m.parallax().map(|p| p.mode) {
        None => mode::PARALLAX_NONE,
        Some(ParallaxMode::Offset) => mode::PARALLAX_OFFSET,
        Some(ParallaxMode::Steep) => mode::PARALLAX_STEEP,
        Some(ParallaxMode::Occlusion) => mode::PARALLAX_OCCLUSION,
        Some(ParallaxMode::Relief) => mode::PARALLAX_RELIEF,
    }
}

/// Whether `m` shades with specular anti-aliasing: it is on and a normal map read through its
/// mip chain gives a spread (a map read at level 0 alone has none: nothing to compute). The
/// specular term is the caller's condition.
pub(crate) fn specular_aa(m: &Material) -> bool {
    let spread = |k: MapKind| m.map(k).is_some_and(|map| map.filter.uses_mips());
    m.specular_aa == crate::scene::SpecularAa::Toksvig && (spread(MapKind::Normal) || spread(MapKind::ObjectNormal))
}

/// The bump mode value of `m` (see [`mode`]).
pub(crate) fn bump_mode(m: &Material) -> u8 {
    match m.bump_mode {
        BumpMode::TexelDifferences => mode::BUMP_TEXEL,
        BumpMode::SurfaceGradient => mode::BUMP_SURFACE_GRADIENT,
    }
}

/// The specular model value of `m`.
pub(crate) fn specular_mode(m: &Material) -> u8 {
    match m.specular_model {
        SpecularModel::Phong => mode::SPECULAR_PHONG,
        SpecularModel::BlinnPhong => mode::SPECULAR_BLINN_PHONG,
    }
}

/// The alpha mode value of `m`.
pub(crate) fn alpha_mode(m: &Material) -> u8 {
    match m.alpha_mode {
        AlphaMode::Opaque => mode::ALPHA_OPAQUE,
        AlphaMode::Mask { .. } => mode::ALPHA_MASK,
        AlphaMode::Blend => mode::ALPHA_BLEND,
    }
}

/// The environment mode value of `m`.
pub(crate) fn env_mode(m: &Material) -> u8 {
    match m.environment {
        None => mode::ENV_NONE,
        Some(EnvironmentMode::Reflect { .. }) => mode::ENV_REFLECT,
        Some(EnvironmentMode::Refract { .. }) => mode::ENV_REFRACT,
    }
}

/// The maps of `m` whose texel edges are anti-aliased in `scene` drawn with `shading` (bit
/// `k` for `MapKind` discriminant `k`; [`VariantKey::smooth_texels`]): those with
/// [`Filter::Nearest`] while [`Scene::texel_aa`] is on, in the specialised and uber shaders.
/// Not the bump (height) map, whose slopes are differences of its own nearest texels (and
/// which parallax and displacement read at explicit levels), nor in the lecture's shader, a
/// port kept as the lecture wrote it, or the floor shader, the one-fetch baseline.
pub(crate) fn smooth_texels(m: &Material, scene: &Scene, shading: Shading) -> u16 {
    if !scene.texel_aa || !matches!(shading, Shading::Specialized | Shading::Uber) {
        return 0;
    }
    MapKind::ALL
        .into_iter()
        .filter(|&k| m.map(k).is_some_and(|map| smooths(k, map)))
        .fold(0, |bits, k| bits | 1 << k as u16)
}

/// Whether `map`, the material's map of `kind`, has its texel edges anti-aliased while
/// [`Scene::texel_aa`] is on ([`smooth_texels`]; the `match` reference asks too).
pub(crate) fn smooths(kind: MapKind, map: &crate::scene::TextureMap) -> bool {
    kind != MapKind::Bump && map.filter == Filter::Nearest
}

/// `HAS_<KIND>_MAP` = 0 or 1 for every map kind, from a bit set of present maps.
pub fn map_defines(maps: u16) -> Vec<(String, String)> {
    MapKind::ALL
        .iter()
        .map(|k| (format!("HAS_{}_MAP", k.name().to_uppercase()), ((maps >> *k as u16) & 1).to_string()))
        .collect()
}

/// Light counts by type, in the frame-uniform packing order.
pub fn light_counts(scene: &Scene) -> [u8; 3] {
    let mut c = [0u8; 3];
    for l in &scene.lights {
        c[l.kind_index()] += 1;
    }
    c
}

impl VariantKey {
    /// The key a material needs in `scene` with `shading`.
    pub fn for_material(m: &Material, scene: &Scene, shading: Shading) -> Self {
        let has_environment = scene.environment.is_some();
        if shading == Shading::Uber {
            // Blending is pipeline state, so blended materials get their own uber pipeline.
            let alpha = if m.alpha_mode == AlphaMode::Blend { mode::ALPHA_BLEND } else { mode::ALPHA_OPAQUE };
            // Light counts are uniforms in the uber-shader, but which slots hold cube maps is
            // a sampler type: with shadows, the counts are part of the key.
            let shadows = shadow_modes(scene);
            let lights = if shadows.iter().any(|&f| f != mode::SHADOW_NONE) { light_counts(scene) } else { [0; 3] };
            let displacement = m.displacement().is_some();
            return Self {
                alpha,
                double_sided: m.double_sided,
                shadows,
                lights,
                displacement,
                ..Self::uber(has_environment)
            };
        }
        let mut maps = 0u16;
        for k in MapKind::ALL {
            if m.map(k).is_some() {
                maps |= 1 << k as u16;
            }
        }
        if shading == Shading::Floor {
            maps &= 1 << MapKind::Diffuse as u16;
        }
        let mut plain_uv = 0u16;
        for k in MapKind::ALL {
            if m.map(k).is_some_and(|map| map.uv_set == 0 && map.transform == UvTransform::default()) {
                plain_uv |= 1 << k as u16;
            }
        }
        plain_uv &= maps;
        let smooth_texels = smooth_texels(m, scene, shading) & maps;
        let full = shading != Shading::Floor;
        let specular_term = full && (m.specular_color != glam::Vec3::ZERO || m.map(MapKind::Specular).is_some());
        Self {
            shading,
            maps,
            plain_uv,
            smooth_texels,
            specular_term,
            packing: Packing::default(),
            emission: full && m.emission_color != glam::Vec3::ZERO,
            unit_factors: if full { unit_factors(m) } else { 0 },
            uv1: full && m.needs_uv1(),
            tangents: full && m.needs_tangents(),
            green_down: full && m.normal_green_down && m.map(MapKind::Normal).is_some(),
            normal_encoding: if full && m.map(MapKind::Normal).is_some() {
                match m.normal_encoding {
                    crate::scene::NormalEncoding::Xyz => 0,
                    crate::scene::NormalEncoding::Xy => 1,
                    crate::scene::NormalEncoding::Octahedral => 2,
                }
            } else {
                0
            },
            specular_aa: full && specular_term && specular_aa(m),
            bump_mode: if full && m.map(MapKind::Bump).is_some() { bump_mode(m) } else { mode::BUMP_TEXEL },
            specular: if full { specular_mode(m) } else { mode::SPECULAR_PHONG },
            alpha: alpha_mode(m),
            env: if full { env_mode(m) } else { mode::ENV_NONE },
            has_environment: full && has_environment && m.environment.is_some(),
            lights: if full { light_counts(scene) } else { [0; 3] },
            double_sided: m.double_sided,
            parallax: if full { parallax_mode(m) } else { mode::PARALLAX_NONE },
            parallax_shadow: full && m.parallax().is_some_and(|p| p.self_shadow),
            parallax_clip: full && m.parallax().is_some_and(|p| p.clip),
            displacement: full && m.displacement().is_some(),
            shadows: if full { shadow_modes(scene) } else { [mode::SHADOW_NONE; MAX_LIGHTS] },
            flat_lights: false,
            flat_shadows: false,
        }
    }

    /// This key with the lights as flat varyings where that pays (see [`Self::flat_lights`]):
    /// `max_slots` the flat slots the device's varyings leave (0 on a GPU, where uniforms are
    /// free: lavapipe's 32 locations leave 23), `triangles` those the material is drawn with.
    pub(crate) fn with_flat_lights(mut self, max_slots: usize, triangles: usize) -> Self {
        self.flat_lights = self.shading == Shading::Specialized
            && !self.displacement
            && flat_light_slots(self.lights) <= max_slots
            && triangles <= FLAT_LIGHTS_MAX_TRIANGLES;
        let slots = self.flat_shadow_slots();
        self.flat_shadows = self.flat_lights && slots > 0 && flat_light_slots(self.lights) + slots <= max_slots;
        self
    }

    /// The layer counts of the directional light slots whose maps have two or more cascades
    /// (the packed order puts directional lights first).
    fn cascaded_slots(&self) -> impl Iterator<Item = usize> + '_ {
        let d = usize::from(self.lights[0]);
        self.shadows[..d.min(MAX_LIGHTS)]
            .iter()
            .filter(|&&f| f != mode::SHADOW_NONE)
            .map(|&f| usize::from(f >> 4) + 1)
            .filter(|&layers| layers > 1)
    }

    /// The flat slots the cascaded maps' uniforms take after the lights' (`glsl/bindings.glsl`):
    /// none without a cascaded map; else one for the camera's forward axis and, for each
    /// cascaded map, four a cascade's projection and three for its texel sizes, params and
    /// splits.
    pub(crate) fn flat_shadow_slots(&self) -> usize {
        let maps: usize = self.cascaded_slots().map(|layers| 4 * layers + 3).sum();
        if maps == 0 { 0 } else { 1 + maps }
    }

    /// This key with the material's maps packed as `p` says (`packing::plan`): a binding and
    /// a fetch fewer for each guest.
    pub(crate) fn with_packing(mut self, p: Packing) -> Self {
        let guests = [(p.specular, MapKind::Specular), (p.gloss.is_some(), MapKind::Gloss)];
        for (_, kind) in guests.into_iter().filter(|g| g.0) {
            let bit = !(1u16 << kind as u16);
            self.maps &= bit;
            self.plain_uv &= bit;
            self.smooth_texels &= bit;
        }
        self.packing = p;
        self
    }

    /// The uber-shader's key: everything on; modes and light counts come from uniforms.
    pub fn uber(has_environment: bool) -> Self {
        Self {
            shading: Shading::Uber,
            maps: (1 << MapKind::COUNT) - 1,
            plain_uv: 0,
            smooth_texels: 0,
            specular_term: true,
            packing: Packing::default(),
            emission: true,
            unit_factors: 0,
            uv1: true,
            tangents: true,
            green_down: false,
            normal_encoding: 0,
            specular_aa: false,
            bump_mode: 0,
            specular: 0,
            alpha: 0,
            env: 0,
            has_environment,
            lights: [0; 3],
            double_sided: false,
            parallax: 0,
            parallax_shadow: false,
            parallax_clip: false,
            displacement: false,
            shadows: [mode::SHADOW_NONE; MAX_LIGHTS],
            flat_lights: false,
            flat_shadows: false,
        }
    }

    /// Whether some light's shadow map is read (set 2 is bound).
    pub fn has_shadows(&self) -> bool {
        self.shadows.iter().any(|&m| m != mode::SHADOW_NONE)
    }

    /// Bit `slot` set for each light slot whose shadow map is read: the set-2 layout.
    pub fn shadow_mask(&self) -> u8 {
        self.shadows.iter().enumerate().fold(0u8, |m, (i, &f)| if f != mode::SHADOW_NONE { m | 1 << i } else { m })
    }

    /// The `HAS_SHADOWS`, `SHADOW_FILTER_<slot>` and `SHADOW_CUBE_<slot>` defines (a slot is a
    /// cube when it holds a point light: the packed order is directional, point, spot).
    fn shadow_defines(&self) -> Vec<(String, String)> {
        let mut d = vec![("HAS_SHADOWS".to_string(), (self.has_shadows() as u8).to_string())];
        let (dl, pl) = (self.lights[0] as usize, self.lights[1] as usize);
        for (slot, f) in self.shadows.iter().enumerate() {
            d.push((format!("SHADOW_FILTER_{slot}"), (f & 15).to_string()));
            d.push((format!("SHADOW_LAYERS_{slot}"), ((f >> 4) + 1).to_string()));
            let cube = (dl..dl + pl).contains(&slot);
            d.push((format!("SHADOW_CUBE_{slot}"), (cube as u8).to_string()));
        }
        d
    }

    /// Whether map `k` is bound.
    pub fn has(&self, k: MapKind) -> bool {
        self.maps & (1 << k as u16) != 0
    }

    /// A short stable name for stats and debug labels, e.g. `main+diffuse+normal/d1p0s0`.
    pub fn name(&self) -> String {
        let mut s = String::from(match self.shading {
            Shading::Specialized => "main",
            Shading::Uber => "uber",
            Shading::Lecture => "lecture",
            Shading::Floor => "floor",
        });
        if self.shading == Shading::Uber {
            let blend = if self.alpha == mode::ALPHA_BLEND { "+blend" } else { "" };
            let sides = if self.double_sided { "+double-sided" } else { "" };
            return format!("{s}{blend}{sides}");
        }
        for k in MapKind::ALL.into_iter().filter(|k| self.has(*k)) {
            s.push('+');
            s.push_str(k.name());
        }
        let flags = [
            (self.maps & !self.plain_uv != 0, "uv-transform"),
            (self.smooth_texels != 0, "smooth-texels"),
            (!self.specular_term, "matte"),
            (self.packing.specular, "packed-specular"),
            (self.packing.gloss == Some(MapKind::Diffuse), "gloss-in-diffuse"),
            (self.packing.gloss == Some(MapKind::Specular), "gloss-in-specular"),
            (self.emission, "emissive"),
            (self.green_down, "green-down"),
            (self.normal_encoding == 1, "two-channel"),
            (self.normal_encoding == 2, "octahedral"),
            (self.specular_aa, "toksvig"),
            (self.bump_mode == mode::BUMP_SURFACE_GRADIENT, "surface-gradient"),
            (self.specular == mode::SPECULAR_BLINN_PHONG, "blinn-phong"),
            (self.alpha == mode::ALPHA_MASK, "mask"),
            (self.alpha == mode::ALPHA_BLEND, "blend"),
            (self.env == mode::ENV_REFLECT, "reflect"),
            (self.env == mode::ENV_REFRACT, "refract"),
            (self.double_sided, "double-sided"),
            (self.has_shadows(), "shadows"),
            (self.parallax == mode::PARALLAX_OFFSET, "parallax-offset"),
            (self.parallax == mode::PARALLAX_STEEP, "parallax-steep"),
            (self.parallax == mode::PARALLAX_OCCLUSION, "parallax-occlusion"),
            (self.parallax == mode::PARALLAX_RELIEF, "parallax-relief"),
            (self.parallax_shadow, "self-shadow"),
            (self.parallax_clip, "uv-clip"),
            (self.flat_lights, "flat-lights"),
            (self.flat_shadows, "flat-shadows"),
            (self.displacement, "displaced"),
        ];
        for (on, name) in flags {
            if on {
                s.push('+');
                s.push_str(name);
            }
        }
        let [d, p, sp] = self.lights;
        s.push_str(&format!("/d{d}p{p}s{sp}"));
        s
    }

    /// The stage files of this variant.
    /// The tessellation stages (control, evaluation) of a displaced variant.
    pub fn tessellation_stages(&self) -> Option<(&'static str, &'static str)> {
        self.displacement.then_some(("displace.tesc", "displace.tese"))
    }

    pub fn stages(&self) -> (&'static str, &'static str) {
        match self.shading {
            Shading::Lecture => ("lecture_bump.vert", "lecture_bump.frag"),
            Shading::Floor => ("floor.vert", "floor.frag"),
            _ => ("main.vert", "main.frag"),
        }
    }

    /// The `#define`s shaderc compiles this variant with. Every switch is defined (0 or 1),
    /// so a misspelt feature is a compile error rather than a silently absent one.
    pub fn defines(&self) -> Vec<(String, String)> {
        let b = |v: bool| (v as u8).to_string();
        let mut d: Vec<(String, String)> =
            MapKind::ALL.iter().map(|k| (format!("HAS_{}_MAP", k.name().to_uppercase()), b(self.has(*k)))).collect();
        d.push(("PLAIN_UV_MASK".into(), format!("{}u", self.plain_uv)));
        d.push(("SMOOTH_TEXEL_MASK".into(), format!("{}u", self.smooth_texels)));
        d.push(("HAS_SMOOTH_TEXELS".into(), b(self.smooth_texels != 0)));
        d.push(("HAS_SPECULAR".into(), b(self.specular_term)));
        d.push(("SPECULAR_IN_DIFFUSE_ALPHA".into(), b(self.packing.specular)));
        let gloss_host = match self.packing.gloss {
            None => 0,
            Some(MapKind::Diffuse) => 1,
            Some(_) => 2,
        };
        d.push(("GLOSS_IN_ALPHA".into(), gloss_host.to_string()));
        d.push(("HAS_EMISSION".into(), b(self.emission)));
        d.push(("UNIT_FACTORS".into(), self.unit_factors.to_string()));
        d.push(("FLAT_LIGHTS".into(), u8::from(self.flat_lights).to_string()));
        d.push(("FLAT_SHADOWS".into(), u8::from(self.flat_shadows).to_string()));
        d.push(("DOUBLE_SIDED".into(), b(self.double_sided)));
        d.push(("HAS_TANGENTS".into(), b(self.tangents)));
        d.push(("HAS_UV1".into(), b(self.uv1)));
        d.push(("HAS_ENVIRONMENT".into(), b(self.has_environment)));
        d.push(("HAS_DISPLACEMENT".into(), b(self.displacement)));
        d.extend(self.shadow_defines());
        if self.shading == Shading::Uber {
            d.push(("UBER".into(), String::new()));
            return d;
        }
        d.push(("NORMAL_GREEN_DOWN".into(), self.green_down.to_string()));
        d.push(("NORMAL_ENCODING".into(), self.normal_encoding.to_string()));
        d.push(("SPECULAR_AA".into(), self.specular_aa.to_string()));
        d.push(("BUMP_MODE".into(), self.bump_mode.to_string()));
        d.push(("SPECULAR_MODEL".into(), self.specular.to_string()));
        d.push(("ALPHA_MODE".into(), self.alpha.to_string()));
        d.push(("ENV_MODE".into(), self.env.to_string()));
        d.push(("PARALLAX_MODE".into(), self.parallax.to_string()));
        d.push(("PARALLAX_SHADOW".into(), self.parallax_shadow.to_string()));
        d.push(("PARALLAX_CLIP".into(), self.parallax_clip.to_string()));
        let [dl, pl, sl] = self.lights;
        d.push(("NUM_DIRECTIONAL".into(), dl.to_string()));
        d.push(("NUM_POINT".into(), pl.to_string()));
        d.push(("NUM_SPOT".into(), sl.to_string()));
        d
    }

    /// The vertex streams the variant's vertex shader reads: the mesh's per-vertex streams
    /// (normals and tangents as [`UNIT_FORMAT`]), and the per-instance object stream (model
    /// and normal matrix, bound once per frame).
    pub(crate) fn streams(&self) -> Vec<VertexStream> {
        let f3 = vk::Format::R32G32B32_SFLOAT;
        let f2 = vk::Format::R32G32_SFLOAT;
        let f4 = vk::Format::R32G32B32A32_SFLOAT;
        let mut s = vec![
            VertexStream::per_vertex(stream::POSITION, f3, 12),
            VertexStream::per_vertex(stream::NORMAL, UNIT_FORMAT, 8),
            VertexStream::per_vertex(stream::UV, f2, 8),
        ];

        if self.tangents {
            s.push(VertexStream::per_vertex(stream::TANGENT, UNIT_FORMAT, 8));
        }
        if self.uv1 {
            s.push(VertexStream::per_vertex(stream::UV1, f2, 8));
        }
        let object = |location, offset| VertexStream {
            binding: stream::OBJECT,
            location,
            format: f4,
            offset,
            columns: 4,
            stride: OBJECT_TRANSFORM_SIZE as u32,
            rate: vk::VertexInputRate::INSTANCE,
        };
        s.push(object(stream::MODEL, 0));
        s.push(object(stream::NORMAL_MATRIX, 64));
        if self.shading == Shading::Floor {
            // floor.vert reads positions, uvs and the model matrix alone.
            s.retain(|v| ![stream::NORMAL, stream::NORMAL_MATRIX].contains(&v.location));
        }
        s
    }

    /// Set-1 bindings: the material UBO plus one sampler per map present (binding = kind + 1).
    /// With `tessellation` (the device has it) the UBO and the height map are visible to the
    /// tessellation stages too (displacement reads them there). The layout is keyed by the
    /// maps alone, so displaced and plain variants with the same maps share it.
    pub(crate) fn material_bindings(&self, tessellation: bool) -> Vec<Binding> {
        let stages = vk::ShaderStageFlags::FRAGMENT;
        let tess = if tessellation {
            vk::ShaderStageFlags::TESSELLATION_CONTROL | vk::ShaderStageFlags::TESSELLATION_EVALUATION
        } else {
            vk::ShaderStageFlags::empty()
        };
        let mut b =
            vec![Binding { binding: set1::MATERIAL_UNIFORMS, kind: BindingKind::Uniform, stages: stages | tess }];
        for k in MapKind::ALL.into_iter().filter(|k| self.has(*k)) {
            let stages = if k == MapKind::Bump { stages | tess } else { stages };
            b.push(Binding { binding: set1::map(k), kind: BindingKind::Texture, stages });
        }
        b
    }

    /// Whether the pipeline blends (alpha mode blend).
    pub fn blends(&self) -> bool {
        self.alpha == mode::ALPHA_BLEND
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn empty_scene() -> Scene {
        crate::scene::builtin::build("showcase")
            .map(|mut s| {
                s.environment = None;
                s.sky = false;
                s.materials.iter_mut().for_each(|m| m.environment = None);
                s.lights = s.lights.iter().map(|l| l.with_shadow(None)).collect();
                s
            })
            .unwrap()
    }

    #[test]
    fn plain_material_needs_no_tangent_stream_and_no_map_bindings() {
        let k = VariantKey::for_material(&Material::default(), &empty_scene(), Shading::Specialized);
        assert!(!k.streams().iter().any(|s| s.location == stream::TANGENT || s.location == stream::UV1));
        assert_eq!(k.material_bindings(false).len(), 1);
        let on: Vec<_> = k.defines().into_iter().filter(|(d, v)| d.starts_with("HAS_") && v != "0").collect();
        assert!(on.is_empty(), "{on:?}");
    }

    #[test]
    fn lights_go_flat_only_on_a_cpu_for_few_triangles_and_plain_specialised_variants() {
        let scene = empty_scene();
        let key = VariantKey::for_material(&scene.materials[0], &scene, Shading::Specialized);
        let flat = |k: VariantKey, cpu: bool, tris| k.with_flat_lights(if cpu { 23 } else { 0 }, tris).flat_lights;
        assert!(flat(key, true, FLAT_LIGHTS_MAX_TRIANGLES));
        assert!(!flat(key, true, FLAT_LIGHTS_MAX_TRIANGLES + 1), "too many triangles");
        assert!(!flat(key, false, 12), "a GPU reads uniforms for free");
        assert!(!flat(VariantKey { displacement: true, ..key }, true, 12), "tessellation sits in between");
        assert!(flat(VariantKey { lights: [4, 2, 1], ..key }, true, 12), "23 slots fit");
        assert!(!flat(VariantKey { lights: [7, 1, 0], ..key }, true, 12), "24 slots do not");
        assert!(flat(VariantKey { lights: [0, 0, 4], ..key }, true, 12), "4 spot lights and the ambient");
        assert!(!flat(VariantKey { lights: [0, 0, 5], ..key }, true, 12), "5 spot lights and the ambient");
        assert!(!flat(VariantKey::uber(false), true, 12), "the uber-shader's light counts are uniforms");
        let on = key.with_flat_lights(23, 12);
        assert!(on.name().contains("+flat-lights") && !key.name().contains("flat"), "{}", on.name());
        assert!(on.defines().contains(&("FLAT_LIGHTS".into(), "1".into())));
        let shadowed = |lights, shadows: &[(usize, u8)]| {
            let mut k = VariantKey { lights, ..key.with_flat_lights(23, 12) };
            k.shadows = [mode::SHADOW_NONE; MAX_LIGHTS];
            for &(slot, layers) in shadows {
                k.shadows[slot] = mode::SHADOW_PCF3 | (layers - 1) << 4;
            }
            k.with_flat_lights(23, 12)
        };
        // A sun with 4 cascades: 3 + 1 + 16 + 3 slots; one layer or a cube: none.
        let sun = shadowed([1, 0, 0], &[(0, 4)]);
        assert_eq!(sun.flat_shadow_slots(), 20);
        assert!(sun.flat_lights && sun.flat_shadows && sun.name().contains("+flat-shadows"));
        assert_eq!(shadowed([1, 1, 0], &[(0, 2), (1, 6)]).flat_shadow_slots(), 12, "the cube keeps uniforms");
        assert!(!shadowed([1, 0, 0], &[(0, 1)]).flat_shadows, "one layer keeps uniforms");
        assert!(!shadowed([0, 1, 0], &[(0, 6)]).flat_shadows, "a cube keeps uniforms");
        let crowded = shadowed([2, 0, 0], &[(0, 4)]);
        assert!(crowded.flat_lights && !crowded.flat_shadows, "26 slots: the lights alone go flat");
        assert!(!shadowed([1, 0, 0], &[]).flat_shadows, "nothing to pass");
        assert_eq!(flat_light_slots([1, 0, 0]), 3);
        assert_eq!(flat_light_slots([0, 1, 0]), 4, "the ambient's own slot");
        assert!(!VariantKey { lights: [2, 0, 0], ..key }.with_flat_lights(5, 12).flat_lights, "6 slots, 5 left");
    }

    #[test]
    fn uber_key_is_the_same_for_every_material() {
        let s = empty_scene();
        let a = VariantKey::for_material(&Material::default(), &s, Shading::Uber);
        let b = VariantKey::for_material(&s.materials[0], &s, Shading::Uber);
        assert_eq!(a, b);
        assert_eq!(a.material_bindings(false).len(), 1 + MapKind::COUNT);
    }
}
