//! Materials: the factors and maps of the shading equation
//!
//! ```text
//! I = k_e + Σ_i g_i v_i [ L_d^i k_d max(0, n·l_i) + L_s^i k_s spec_i^α ] + k_a L_a + k_d L_map
//! ```
//!
//! `g_i` is light i's attenuation and spot cone, applied per light so emission and ambient are
//! not attenuated; `v_i` its shadow visibility; `L_map` the light map's baked incident light.
//!
//! Every map is optional and each has its own sampler (wrap mode, filter) and UV transform,
//! so a material is a list of [`TextureMap`]s indexed by [`MapKind`]. What a map does:
//!
//! | map | colour space | role |
//! | --- | --- | --- |
//! | diffuse | sRGB | `k_d = diffuse_color × texel`; its alpha joins the opacity |
//! | ambient | sRGB | `k_a = ambient_color × texel` (without it, `k_a = ambient_color × k_d`'s texel) |
//! | specular | sRGB | `k_s = specular_color × texel` |
//! | gloss | UNORM | `α = 2^(11·g)`, g = red channel: exponents 1 … 2048 |
//! | emission | sRGB | `k_e = emission_color × texel`, independent of normals and lights |
//! | normal | UNORM | tangent-space normal `n = 2·texel − 1` (optionally green-down, two-channel) |
//! | object normal | UNORM | object-space normal `n = 2·texel − 1`; no tangents needed |
//! | bump | UNORM | height field (red channel) perturbing `n` ([`BumpMode`]) |
//! | alpha | UNORM | red channel multiplies the opacity ([`AlphaMode`]) |
//! | light map | sRGB or float | baked incident light `L_map` on uv set 1: adds `k_d × L_map` |

use super::normal_encoding::{NormalEncoding, NormalFormat};
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::{ColorSpace, Texture};

/// The kinds of 2D map a material can carry; the discriminant is the map's slot in
/// [`Material::maps`], its bit in the variant key and (plus one) its set-1 binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MapKind {
    /// `k_d` (sRGB).
    Diffuse = 0,
    /// `k_a` (sRGB).
    Ambient,
    /// `k_s` (sRGB).
    Specular,
    /// `α` (UNORM).
    Gloss,
    /// `k_e` (sRGB).
    Emission,
    /// Tangent-space normal (UNORM).
    Normal,
    /// Object-space normal (UNORM).
    ObjectNormal,
    /// Height (UNORM).
    Bump,
    /// Opacity (UNORM).
    Alpha,
    /// Precomputed incident light on uv set 1 (sRGB or float).
    LightMap,
}

impl MapKind {
    /// Number of kinds.
    pub const COUNT: usize = 10;
    /// Every kind, in slot order.
    pub const ALL: [MapKind; MapKind::COUNT] = [
        MapKind::Diffuse,
        MapKind::Ambient,
        MapKind::Specular,
        MapKind::Gloss,
        MapKind::Emission,
        MapKind::Normal,
        MapKind::ObjectNormal,
        MapKind::Bump,
        MapKind::Alpha,
        MapKind::LightMap,
    ];

    /// Lower-case name used in scene files, stats and GLSL defines (`HAS_<NAME>_MAP`).
    pub fn name(self) -> &'static str {
        match self {
            MapKind::Diffuse => "diffuse",
            MapKind::Ambient => "ambient",
            MapKind::Specular => "specular",
            MapKind::Gloss => "gloss",
            MapKind::Emission => "emission",
            MapKind::Normal => "normal",
            MapKind::ObjectNormal => "object_normal",
            MapKind::Bump => "bump",
            MapKind::Alpha => "alpha",
            MapKind::LightMap => "light",
        }
    }

    /// The colour spaces this kind accepts: colour maps are sRGB, data maps UNORM or float
    /// (a 16-bit map loads as float, to keep its precision); light maps sRGB or float.
    pub fn accepts(self, cs: ColorSpace) -> bool {
        match self {
            MapKind::Diffuse | MapKind::Ambient | MapKind::Specular | MapKind::Emission => cs == ColorSpace::Srgb,
            MapKind::LightMap => cs != ColorSpace::Linear,
            _ => cs != ColorSpace::Srgb,
        }
    }
}

/// What happens outside [0, 1] in u and v.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    /// Tile.
    #[default]
    Repeat,
    /// Tile, mirroring every other tile.
    MirroredRepeat,
    /// Repeat the edge texel.
    ClampToEdge,
    /// Use the border colour (opaque black).
    ClampToBorder,
}

/// How texels are filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Filter {
    /// Nearest texel, level 0 only.
    Nearest,
    /// Bilinear, level 0 only.
    Linear,
    /// Trilinear over the mip chain.
    #[default]
    Mipmapped,
    /// Trilinear plus anisotropic filtering up to the scene's anisotropy.
    Anisotropic,
    /// Nearest texel of the nearest mip level (OpenGL's `NEAREST_MIPMAP_NEAREST`).
    NearestMipmapNearest,
    /// Bilinear within the nearest mip level (`LINEAR_MIPMAP_NEAREST`: what an engine's
    /// "bilinear" setting means — mipmapped, without blending two levels).
    LinearMipmapNearest,
}

impl Filter {
    /// Whether the map reads a mip chain (else level 0 only).
    pub fn uses_mips(self) -> bool {
        !matches!(self, Filter::Nearest | Filter::Linear)
    }

    /// Whether texels within a level are blended bilinearly (else the nearest one).
    pub fn linear_texels(self) -> bool {
        !matches!(self, Filter::Nearest | Filter::NearestMipmapNearest)
    }

    /// Whether two mip levels are blended (trilinear), else the nearest level is read.
    pub fn linear_mips(self) -> bool {
        matches!(self, Filter::Mipmapped | Filter::Anisotropic)
    }
}

/// A per-map UV transform applied in the shader:
/// `uv' = R(rotation) · (uv · scale) + offset` (rotation about the uv origin, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    /// Tiling (repeat count).
    pub scale: Vec2,
    /// Shift, after scale and rotation.
    pub offset: Vec2,
    /// Counter-clockwise rotation in radians.
    pub rotation: f32,
}

impl Default for UvTransform {
    fn default() -> Self {
        Self { scale: Vec2::ONE, offset: Vec2::ZERO, rotation: 0.0 }
    }
}

impl UvTransform {
    /// Applies the transform.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let s = uv * self.scale;
        let (sin, cos) = self.rotation.sin_cos();
        Vec2::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y) + self.offset
    }

    fn is_finite(&self) -> bool {
        self.scale.is_finite() && self.offset.is_finite() && self.rotation.is_finite()
    }
}

/// One map of a material: a texture with its sampler state, UV transform and UV set.
#[derive(Clone, Debug)]
pub struct TextureMap {
    /// The image (shared: the same texture in two materials is uploaded once).
    pub texture: Arc<Texture>,
    /// Wrap mode (u and v).
    pub wrap: Wrap,
    /// Filter.
    pub filter: Filter,
    /// UV transform.
    pub transform: UvTransform,
    /// Which uv set to read: 0, or 1 (light maps default to 1).
    pub uv_set: u8,
    /// For a height (bump) map: the texels are depths (bright = deep, the convention of most
    /// published parallax textures) rather than heights (bright = high, the default).
    pub depth: bool,
}

impl TextureMap {
    /// A map with default sampling (repeat, mipmapped, identity transform, uv set 0).
    pub fn new(texture: Arc<Texture>) -> Self {
        Self {
            texture,
            wrap: Wrap::Repeat,
            filter: Filter::Mipmapped,
            transform: UvTransform::default(),
            uv_set: 0,
            depth: false,
        }
    }

    /// Sets the wrap mode.
    pub fn wrap(mut self, wrap: Wrap) -> Self {
        self.wrap = wrap;
        self
    }

    /// Sets the filter.
    pub fn filter(mut self, filter: Filter) -> Self {
        self.filter = filter;
        self
    }

    /// Sets the UV transform.
    pub fn transform(mut self, t: UvTransform) -> Self {
        self.transform = t;
        self
    }

    /// Sets the uv set.
    pub fn uv_set(mut self, set: u8) -> Self {
        self.uv_set = set;
        self
    }
}

/// Specular lobe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum SpecularModel {
    /// `(r·v)^α` with `r = reflect(−l, n)`: the lecture's fragment shader.
    #[default]
    Phong,
    /// `(h·n)^α` with `h = normalize(l + v)`: the shading equation's form (docs/ARCHITECTURE.md).
    BlinnPhong,
}

/// How a bump (height) map perturbs the normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum BumpMode {
    /// Central differences of the height in texel space, along the tangent frame (needs
    /// tangents); equals the normal map derived from the same height.
    #[default]
    TexelDifferences,
    /// Screen-space derivatives of position and height (Mikkelsen's surface gradient): no
    /// tangents needed.
    SurfaceGradient,
}

/// How the parallax step finds where the view ray meets the height field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ParallaxMode {
    /// One lookup: the uv moves by the height at the entry point along the view direction's
    /// tangent-plane part, not divided by its normal part ("offset limiting", Welsh 2004), so
    /// the offset stays bounded at grazing angles.
    Offset,
    /// Steep parallax: march down in layers, take the first layer below the surface.
    Steep,
    /// Parallax occlusion mapping: the march, then secant (regula falsi) refinement of the
    /// crossing between the last two layers.
    #[default]
    Occlusion,
    /// Relief mapping: the march, then binary-search refinement of the crossing.
    Relief,
}

impl ParallaxMode {
    /// Every mode with its scene-file name.
    pub const ALL: [(ParallaxMode, &'static str); 4] = [
        (ParallaxMode::Offset, "offset"),
        (ParallaxMode::Steep, "steep"),
        (ParallaxMode::Occlusion, "occlusion"),
        (ParallaxMode::Relief, "relief"),
    ];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(m, _)| *m == self).map_or("?", |(_, n)| n)
    }

    /// Refinement steps after the march, unless a material chooses: one secant step for
    /// occlusion (regula falsi inside the final layer converges at once on a height field
    /// smooth at the layer's scale: against `truth` on `parallax` more steps change FLIP by
    /// under 0.0001), five halvings for relief (bisection gains a bit a step: the bracket
    /// shrinks to 1/32 of a layer), none for the modes that do not refine.
    pub fn default_refine(self) -> u32 {
        match self {
            ParallaxMode::Occlusion => 1,
            ParallaxMode::Relief => 5,
            ParallaxMode::Offset | ParallaxMode::Steep => 0,
        }
    }

    /// Parses a scene-file name.
    pub fn parse(s: &str) -> crate::Result<Self> {
        Self::ALL.iter().find(|(_, n)| *n == s).map(|(m, _)| *m).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|(_, n)| *n).collect();
            crate::Error::invalid("parallax mode", format!("`{s}`; expected one of {}", names.join(", ")))
        })
    }
}

/// Parallax mapping from the material's height (bump) map: the lookup uv of every map on uv
/// set 0 moves to where the view ray meets the height field below the surface.
///
/// The height field lives in the surface's tangent frame with uv as its horizontal units: a
/// texel of height `h` lies `scale · (1 − h)` below the surface (`scale · h` for a depth map),
/// so `scale` is the deepest point's depth in uv units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parallax {
    /// How the hit is found.
    pub mode: ParallaxMode,
    /// Depth of the deepest point, in uv units (0 < scale ≤ 0.5).
    pub scale: f32,
    /// Layers of the march seen head-on ...
    pub min_layers: u32,
    /// ... and at grazing angles (the count blends with the view angle's cosine); 1..=256.
    pub max_layers: u32,
    /// Refinement steps after the march (secant for occlusion, bisection for relief); 0..=16,
    /// by default the mode's own ([`ParallaxMode::default_refine`]).
    pub refine: u32,
    /// Self-shadowing: each light is hidden by the height field between the hit and it (a hard
    /// shadow, as the lights are ideal, its edge spread over 1/64 of the depth scale).
    pub self_shadow: bool,
    /// Discard fragments whose displaced uv leaves [0, 1]² (silhouettes of parallax quads whose
    /// uvs span [0, 1]; tile through the map's uv transform).
    pub clip: bool,
}

impl Default for Parallax {
    fn default() -> Self {
        Self::new(ParallaxMode::Occlusion)
    }
}

impl Parallax {
    /// The defaults for `mode`: its own refinement steps ([`ParallaxMode::default_refine`]).
    pub fn new(mode: ParallaxMode) -> Self {
        Self {
            mode,
            scale: 0.05,
            min_layers: 8,
            max_layers: 32,
            refine: mode.default_refine(),
            self_shadow: false,
            clip: false,
        }
    }

    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.scale.is_finite() && self.scale > 0.0 && self.scale <= 0.5) {
            return Err(format!("parallax scale {} must be in (0, 0.5]", self.scale));
        }
        if !(1..=256).contains(&self.min_layers) || !(self.min_layers..=256).contains(&self.max_layers) {
            return Err(format!(
                "parallax layers {}..{} must satisfy 1 <= min_layers <= max_layers <= 256",
                self.min_layers, self.max_layers
            ));
        }
        if self.refine > 16 {
            return Err(format!("parallax refine {} must be at most 16", self.refine));
        }
        Ok(())
    }
}

/// Displacement mapping: the mesh is tessellated on the GPU and every generated vertex moves
/// along its normal by the height (bump) map, so the silhouette changes too.
///
/// The same height-field model as [`Parallax`]: the mesh surface is the top (height 1) and a
/// texel of height `h` lies `scale · (1 − h)` below it (`scale · h` for a depth map), here in
/// object-space units along the normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Displacement {
    /// Depth of the deepest point, object-space units along the normal.
    pub scale: f32,
    /// The largest tessellation level (1..=64; the device's limit caps it further).
    pub max_level: u32,
    /// Target length of a tessellated edge on screen, pixels: each edge's level is its
    /// projected length over this (so distant patches stay coarse), from its two end points
    /// alone (so the two triangles sharing an edge agree: no cracks).
    pub edge_px: f32,
}

impl Default for Displacement {
    fn default() -> Self {
        Self { scale: 0.05, max_level: 32, edge_px: 8.0 }
    }
}

impl Displacement {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.scale.is_finite() && self.scale.abs() <= 1e3) {
            return Err(format!("displacement scale {} must be finite", self.scale));
        }
        if !(1..=64).contains(&self.max_level) {
            return Err(format!("displacement max_level {} must be in 1..=64", self.max_level));
        }
        if !(self.edge_px.is_finite() && self.edge_px >= 1.0) {
            return Err(format!("displacement edge_px {} must be at least 1", self.edge_px));
        }
        Ok(())
    }
}

/// How opacity is used.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AlphaMode {
    /// Ignore opacity.
    #[default]
    Opaque,
    /// Alpha test: fragments with opacity below `cutoff` are discarded.
    Mask {
        /// Threshold in [0, 1].
        cutoff: f32,
    },
    /// Blend over what is behind, drawn after the opaque objects, sorted back to front.
    Blend,
}

/// The largest uv scale or offset a map's transform may have: at 2¹⁶ an f32 uv's step is
/// 1/128 of the map, a texel of a 128-texel map; beyond it neighbouring texels merge and the
/// derivatives that choose the mip level come out zero or not a number.
pub const MAX_UV: f32 = 65536.0;

/// What a material does with the scene's environment map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnvironmentMode {
    /// Adds `strength · F · env(reflect(−v, n))`, `F` Schlick's Fresnel with `F0` from `ior`.
    Reflect {
        /// Weight of the reflection.
        strength: f32,
    },
    /// Replaces a `strength` share of the local shading by `F·env(r) + (1 − F)·env(t)`, with
    /// `t = refract(−v, n, 1/ior)`.
    Refract {
        /// Weight of the see-through look.
        strength: f32,
    },
}

/// Specular anti-aliasing: what a mipmapped normal map's filtering does to the highlight.
///
/// Far away (or at grazing angles) one pixel covers many texels of a bumpy normal map; the
/// filtered texel is their *average* normal, and shading with it draws the sharp highlight
/// of a smooth surface where the true pixel averages many small ones — a highlight that
/// shimmers and is too bright and too narrow. The spread of the averaged normals is what is
/// lost.
///
/// On by default: it costs a few arithmetic operations in the variants that have a normal map
/// and a specular term (nothing elsewhere) and brings minified normal maps closer to the
/// supersampled truth (`docs/ACCURACY.md`), while a map seen up close shades exactly as without.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SpecularAa {
    /// Shade with the filtered normal as it is.
    Off,
    /// Toksvig (2005): the averaged normal's length `|m|` gives the spread, `σ² = (1 − |m|)/|m|`,
    /// and the exponent becomes `α' = α / (1 + k·α·σ²)` (`k` = 1 for Blinn-Phong's `n·h`, 4 for
    /// Phong's `r·v`, whose angle is twice the normal's), with `k_s` scaled by
    /// `(1 + α')/(1 + α)` so the unnormalised lobe keeps its integral. The spread is made with
    /// the mip chain ([`super::MipRule::NormalSpread`]) from the unit level-0 normals and read
    /// from the map's alpha, so a map seen up close (level 0) shades exactly as without it.
    #[default]
    Toksvig,
}

impl SpecularAa {
    /// `off` or `toksvig` (scene files, `--specular-aa`, sweeps).
    pub fn parse(s: &str) -> crate::Result<Self> {
        match s {
            "off" | "none" => Ok(Self::Off),
            "toksvig" => Ok(Self::Toksvig),
            _ => Err(crate::Error::invalid("specular anti-aliasing", format!("`{s}`; known: off, toksvig"))),
        }
    }

    /// The name [`SpecularAa::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Self::Off => "off",
            Self::Toksvig => "toksvig",
        }
    }
}

/// A surface's factors and maps (see the module docs for each map's role).
#[derive(Clone, Debug)]
pub struct Material {
    /// For debug names and error messages.
    pub name: String,
    /// `k_d` factor (linear RGB).
    pub diffuse_color: Vec3,
    /// `k_a` factor (linear RGB).
    pub ambient_color: Vec3,
    /// `k_s` factor (linear RGB).
    pub specular_color: Vec3,
    /// `k_e` factor (linear RGB).
    pub emission_color: Vec3,
    /// `α` without a gloss map (≥ 1).
    pub shininess: f32,
    /// Opacity factor in [0, 1] (MTL `d`).
    pub opacity: f32,
    /// Index of refraction (MTL `Ni`): Fresnel `F0 = ((ior − 1)/(ior + 1))²` and refraction.
    pub ior: f32,
    /// Phong or Blinn-Phong.
    pub specular_model: SpecularModel,
    /// Opaque, mask or blend.
    pub alpha_mode: AlphaMode,
    /// The maps, indexed by [`MapKind`] discriminant.
    pub maps: [Option<TextureMap>; MapKind::COUNT],
    /// The normal map is DirectX-style (green points down): its y is negated.
    pub normal_green_down: bool,
    /// How the normal map's texels hold the normal: xyz, xy with z rebuilt as
    /// `sqrt(1 − x² − y²)` (two-channel maps), or octahedral
    /// ([`normal_encoding`](super::normal_encoding)).
    pub normal_encoding: NormalEncoding,
    /// Specular anti-aliasing for the normal maps; set it with [`Material::set_specular_aa`],
    /// which prepares the maps' mip chains.
    pub specular_aa: SpecularAa,
    /// How the bump map perturbs the normal.
    pub bump_mode: BumpMode,
    /// Bump strength: height units per texel (MTL `-bm`); 1 means a full 0→1 step across one
    /// texel tilts the normal by 45°.
    pub bump_scale: f32,
    /// Reflection or refraction of the scene's environment.
    pub environment: Option<EnvironmentMode>,
    /// Render both faces (no back-face culling).
    pub double_sided: bool,
    /// Parallax mapping from the height (bump) map, if any.
    pub parallax: Option<Parallax>,
    /// Displacement mapping (tessellation) from the height (bump) map, if any.
    pub displacement: Option<Displacement>,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            name: "default".into(),
            diffuse_color: Vec3::splat(0.8),
            ambient_color: Vec3::splat(1.0),
            specular_color: Vec3::ZERO,
            emission_color: Vec3::ZERO,
            shininess: 32.0,
            opacity: 1.0,
            ior: 1.5,
            specular_model: SpecularModel::Phong,
            alpha_mode: AlphaMode::Opaque,
            maps: Default::default(),
            normal_green_down: false,
            normal_encoding: NormalEncoding::Xyz,
            specular_aa: SpecularAa::Toksvig,
            bump_mode: BumpMode::TexelDifferences,
            bump_scale: 1.0,
            environment: None,
            double_sided: false,
            parallax: None,
            displacement: None,
        }
    }
}

impl Material {
    /// A named default material.
    pub fn named(name: impl Into<String>) -> Self {
        Self { name: name.into(), ..Default::default() }
    }

    /// The map of `kind`, if any.
    pub fn map(&self, kind: MapKind) -> Option<&TextureMap> {
        self.maps[kind as usize].as_ref()
    }

    /// Sets (or clears) the map of `kind`; light maps default to uv set 1. A normal map set
    /// while specular anti-aliasing is on is prepared for it.
    pub fn set_map(&mut self, kind: MapKind, map: Option<TextureMap>) {
        let map = map.map(|m| if kind == MapKind::LightMap && m.uv_set == 0 { m.uv_set(1) } else { m });
        self.maps[kind as usize] = map.map(|m| self.prepared_for_specular_aa(kind, m));
    }

    /// Turns specular anti-aliasing on or off. On, the tangent- and object-space normal maps
    /// are replaced by copies prepared for it ([`super::Texture::with_normal_spread`]).
    pub fn set_specular_aa(&mut self, aa: SpecularAa) {
        self.specular_aa = aa;
        for kind in [MapKind::Normal, MapKind::ObjectNormal] {
            let map = self.maps[kind as usize].take();
            self.set_map(kind, map);
        }
    }

    /// The encoding the map of `kind` holds its normals in (object-space maps are xyz).
    fn normal_map_encoding(&self, kind: MapKind) -> NormalEncoding {
        if kind == MapKind::Normal { self.normal_encoding } else { NormalEncoding::Xyz }
    }

    /// `map`, prepared for specular anti-aliasing if it is a normal map and that is on.
    fn prepared_for_specular_aa(&self, kind: MapKind, map: TextureMap) -> TextureMap {
        let rule = super::MipRule::NormalSpread(self.normal_map_encoding(kind));
        let normal = matches!(kind, MapKind::Normal | MapKind::ObjectNormal);
        if !normal || self.specular_aa == SpecularAa::Off || map.texture.mips == rule {
            return map;
        }
        // In place where this map holds the only reference (a texture just loaded), else a copy.
        let mut map = map;
        Arc::make_mut(&mut map.texture).prepare_normal_spread(self.normal_map_encoding(kind));
        map
    }

    /// Stores the tangent-space normal map in `format` (the loaders' conversion: each texel
    /// decoded with the current encoding, encoded again and quantised) and decodes it so.
    /// Without a normal map, nothing changes.
    pub fn set_normal_format(&mut self, format: NormalFormat) -> crate::Result<()> {
        let Some(map) = self.map(MapKind::Normal).cloned() else { return Ok(()) };
        let texture = Arc::new(format.convert(&map.texture, self.normal_encoding)?);
        self.normal_encoding = format.encoding();
        self.set_map(MapKind::Normal, Some(TextureMap { texture, ..map }));
        Ok(())
    }

    /// Builder form of [`Material::set_map`] taking just a texture.
    pub fn with_map(mut self, kind: MapKind, texture: Arc<Texture>) -> Self {
        self.set_map(kind, Some(TextureMap::new(texture)));
        self
    }

    /// Whether shading needs per-vertex tangents: a tangent-space normal map, a bump map in
    /// texel-difference mode, or parallax (the view ray is marched in the tangent frame).
    pub fn needs_tangents(&self) -> bool {
        self.map(MapKind::Normal).is_some()
            || (self.map(MapKind::Bump).is_some() && self.bump_mode == BumpMode::TexelDifferences)
            || self.parallax.is_some()
    }

    /// The displacement settings when they apply (a height map is present).
    pub fn displacement(&self) -> Option<&Displacement> {
        self.displacement.as_ref().filter(|_| self.map(MapKind::Bump).is_some())
    }

    /// The parallax settings when they apply (a height map is present).
    pub fn parallax(&self) -> Option<&Parallax> {
        self.parallax.as_ref().filter(|_| self.map(MapKind::Bump).is_some())
    }

    /// Whether any map reads uv set 1.
    pub fn needs_uv1(&self) -> bool {
        self.maps.iter().flatten().any(|m| m.uv_set == 1)
    }

    /// Checks factors and maps, with errors naming the material and the fault.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |m: String| Err(crate::Error::invalid("material", format!("`{}`: {m}", self.name)));
        let colors = [self.diffuse_color, self.ambient_color, self.specular_color, self.emission_color];
        if colors.iter().any(|c| !c.is_finite() || c.min_element() < 0.0) {
            return bad("colours must be finite and non-negative".into());
        }
        if !(self.shininess.is_finite() && self.shininess >= 1.0) {
            return bad(format!("shininess {} must be >= 1", self.shininess));
        }
        if !(0.0..=1.0).contains(&self.opacity) {
            return bad(format!("opacity {} must be in [0, 1]", self.opacity));
        }
        if !(self.ior.is_finite() && self.ior >= 1.0) {
            return bad(format!("ior {} must be >= 1", self.ior));
        }
        if !self.bump_scale.is_finite() {
            return bad("bump scale is not finite".into());
        }
        if let Some(EnvironmentMode::Reflect { strength } | EnvironmentMode::Refract { strength }) = self.environment {
            if !(0.0..=1.0).contains(&strength) {
                return bad(format!("environment strength {strength} must be in [0, 1]"));
            }
        }
        if let AlphaMode::Mask { cutoff } = self.alpha_mode {
            if !(0.0..=1.0).contains(&cutoff) {
                return bad(format!("alpha cutoff {cutoff} must be in [0, 1]"));
            }
        }
        if self.map(MapKind::Normal).is_some() && self.map(MapKind::ObjectNormal).is_some() {
            return bad("has both a tangent-space and an object-space normal map; use one".into());
        }
        // The tangent frame follows uv set 0's axes, so a map read in that frame must not be
        // rotated, mirrored or read through uv set 1 — its slopes would point the wrong way.
        if let Some(p) = &self.parallax {
            if self.map(MapKind::Bump).is_none() {
                return bad("parallax needs a height (bump) map".into());
            }
            p.validate().or_else(bad)?;
        }
        if let Some(d) = &self.displacement {
            match self.map(MapKind::Bump) {
                None => return bad("displacement needs a height (bump) map".into()),
                // The tessellation stage reads the height at uv set 0.
                Some(m) if m.uv_set != 0 => return bad("displacement reads its height map through uv set 0".into()),
                Some(_) => {}
            }
            d.validate().or_else(bad)?;
        }
        for kind in [MapKind::Normal, MapKind::Bump] {
            let frame_bound =
                kind == MapKind::Normal || self.bump_mode == BumpMode::TexelDifferences || self.parallax.is_some();
            if let Some(m) = self.map(kind).filter(|_| frame_bound) {
                let t = m.transform;
                if m.uv_set != 0 || t.rotation != 0.0 || t.scale.min_element() <= 0.0 {
                    return bad(format!(
                        "{} map must use uv set 0 without rotation or mirroring (the tangent frame follows uv set 0)",
                        kind.name()
                    ));
                }
            }
        }
        for kind in MapKind::ALL {
            let Some(m) = self.map(kind) else { continue };
            if m.texture.is_cube() {
                return bad(format!("{} map `{}` is a cube map", kind.name(), m.texture.name));
            }
            if !kind.accepts(m.texture.color_space) {
                return bad(format!(
                    "{} map `{}` is {:?}; colour maps must be sRGB and data maps linear (UNORM)",
                    kind.name(),
                    m.texture.name,
                    m.texture.color_space
                ));
            }
            if m.uv_set > 1 || !m.transform.is_finite() {
                return bad(format!("{} map: uv set must be 0 or 1 and the transform finite", kind.name()));
            }
            let t = m.transform;
            if t.scale.abs().max_element() > MAX_UV || t.offset.abs().max_element() > MAX_UV {
                return bad(format!(
                    "{} map: uv scale {} and offset {} must be within ±{MAX_UV} (past it an f32 uv cannot tell \
                     the texels of a 128-texel map apart)",
                    kind.name(),
                    t.scale,
                    t.offset
                ));
            }
            // Specular anti-aliasing reads the spread from the alpha the mip rule makes.
            let rule = super::MipRule::NormalSpread(self.normal_map_encoding(kind));
            let normal = matches!(kind, MapKind::Normal | MapKind::ObjectNormal);
            if normal && self.specular_aa == SpecularAa::Toksvig && m.texture.mips != rule {
                return bad(format!(
                    "{} map `{}` is not prepared for specular anti-aliasing in the {:?} encoding (its mip \
                     levels carry the normals' spread): set normal_encoding before the map, or call \
                     Material::set_specular_aa after changing it",
                    kind.name(),
                    m.texture.name,
                    self.normal_map_encoding(kind)
                ));
            }
        }
        Ok(())
    }
}
