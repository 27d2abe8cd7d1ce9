//! What to draw: meshes, materials (maps + factors), textures, lights, a camera.
//!
//! A [`Scene`] is plain CPU data. It knows nothing about Vulkan; the `render` layer decides
//! what of it needs uploading (for example, tangents only for meshes whose material has a
//! normal map) and the `reference` layer evaluates the same data on the CPU in f64.

pub mod builtin;
pub mod file;
pub mod image_io;
pub mod many_objects;
pub mod material;
pub mod mipmap;
pub mod normal_encoding;
pub mod obj;
pub mod procedural;
pub mod projector;
pub mod shapes;
pub mod storage;
pub mod tangent;
pub mod warnings;

use std::sync::Arc;

use glam::{DMat4, DVec3, Mat4, Vec2, Vec3, Vec4};

pub use material::{
    AlphaMode, BumpMode, Displacement, EnvironmentMode, Filter, MapKind, Material, Parallax, ParallaxMode, SpecularAa,
    SpecularModel, TextureMap, UvTransform, Wrap,
};
pub use normal_encoding::{NormalEncoding, NormalFormat};
pub use storage::SrgbStorage;

/// How the texel bytes of a [`Texture`] are to be interpreted.
///
/// Colour maps (diffuse, specular colour, emission, ambient) are authored in sRGB and must be
/// decoded to linear before shading; data maps (normal, height, gloss) are linear and must
/// *never* be sRGB-decoded — decoding a normal map bends every normal towards the origin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// Sampled through an `_SRGB` format: the hardware decodes to linear.
    Srgb,
    /// Sampled through a `_UNORM` format: bytes / 255.
    Linear,
    /// Linear floats (`rgba32f`), sampled through `R32G32B32A32_SFLOAT`: HDR light maps and
    /// environments.
    Float,
}

impl ColorSpace {
    /// Bytes a texel of a texture in this colour space takes on the GPU, sRGB maps stored as
    /// `storage` resolves (16-bit linear takes 8, the other formats are RGBA8 or RGBA32F).
    pub fn gpu_bytes_per_texel(self, storage: SrgbStorage) -> u32 {
        match self {
            ColorSpace::Srgb if storage == SrgbStorage::Linear16 => 8,
            ColorSpace::Srgb | ColorSpace::Linear => 4,
            ColorSpace::Float => 16,
        }
    }
}

/// `v` (in [0, 1]) rounded to the nearest 16-bit UNORM value, k/65535, which f32 holds to
/// within half an ulp and the GPU's `R16G16B16A16_UNORM` exactly.
pub(crate) fn round_unorm16(v: f32) -> f32 {
    ((f64::from(v) * 65535.0).round() / 65535.0) as f32
}

/// An RGBA image (RGBA8 or RGBA32F) with its colour space; 1 layer, or 6 for a cube map.
#[derive(Clone, Debug)]
pub struct Texture {
    /// For debug names and error messages.
    pub name: String,
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// 1 for a 2D texture, 6 for a cube map (faces +X, −X, +Y, −Y, +Z, −Z, Vulkan's order,
    /// each face seen from the cube's centre with v = 0 at the face's top).
    pub layers: u32,
    /// Row-major RGBA8, `width * height * 4 * layers` bytes, first row at v = 0 (empty for
    /// [`ColorSpace::Float`]).
    pub rgba8: Vec<u8>,
    /// Row-major linear RGBA f32, for [`ColorSpace::Float`] only.
    pub rgba32f: Vec<f32>,
    /// How to decode the texels.
    pub color_space: ColorSpace,
    /// How its mip levels are made from level 0.
    pub mips: MipRule,
    /// A float texture whose texels are 16-bit UNORM values (k/65535: a 16-bit PNG, an
    /// `rg16` or `oct24` normal map; [`Texture::quantized_to_unorm16`]): the GPU holds it as
    /// `R16G16B16A16_UNORM`, exactly, in half the memory of `R32G32B32A32_SFLOAT` (which it
    /// falls back to where the device cannot filter the 16-bit format). Its mip levels are
    /// rounded to 16 bits as they are made, so the references read what the GPU does.
    pub unorm16: bool,
}

/// How a texture's mip levels are made from level 0 ([`mipmap`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MipRule {
    /// Each level averages the one above (in linear light for sRGB textures).
    #[default]
    Average,
    /// A normal map stored in this encoding, prepared for specular anti-aliasing
    /// ([`Texture::with_normal_spread`]): RGB averages as [`MipRule::Average`] does, and alpha
    /// holds `1 − σ`, the spread of the level-0 unit normals each texel covers (module docs
    /// of [`mipmap`]). Level 0's alpha is 1: a texel has no spread of its own.
    NormalSpread(NormalEncoding),
}

impl Texture {
    /// A texture from raw RGBA8 bytes; the length must match the size.
    pub fn new(
        name: impl Into<String>,
        width: u32,
        height: u32,
        rgba8: Vec<u8>,
        color_space: ColorSpace,
    ) -> crate::Result<Self> {
        let name = name.into();
        if width == 0 || height == 0 || rgba8.len() != width as usize * height as usize * 4 {
            return Err(crate::Error::invalid(
                "texture",
                format!(
                    "`{name}` is {width}x{height} but holds {} bytes (expected {})",
                    rgba8.len(),
                    width as usize * height as usize * 4
                ),
            ));
        }
        if color_space == ColorSpace::Float {
            return Err(crate::Error::invalid("texture", format!("`{name}`: float textures use Texture::new_float")));
        }
        Ok(Self {
            name,
            width,
            height,
            layers: 1,
            rgba8,
            rgba32f: Vec::new(),
            color_space,
            mips: MipRule::Average,
            unorm16: false,
        })
    }

    /// A linear float texture (light maps, HDR environments); `rgba` holds 4 floats a texel.
    pub fn new_float(name: impl Into<String>, width: u32, height: u32, rgba: Vec<f32>) -> crate::Result<Self> {
        let name = name.into();
        if width == 0 || height == 0 || rgba.len() != width as usize * height as usize * 4 {
            return Err(crate::Error::invalid(
                "texture",
                format!("`{name}` is {width}x{height} but holds {} floats", rgba.len()),
            ));
        }
        if rgba.iter().any(|v| !v.is_finite()) {
            return Err(crate::Error::invalid("texture", format!("`{name}` holds a non-finite value")));
        }
        Ok(Self {
            name,
            width,
            height,
            layers: 1,
            rgba8: Vec::new(),
            rgba32f: rgba,
            color_space: ColorSpace::Float,
            mips: MipRule::Average,
            unorm16: false,
        })
    }

    /// This float texture rounded to 16-bit UNORM values (k/65535), which the GPU then holds
    /// as `R16G16B16A16_UNORM` ([`Texture::unorm16`]); values already so (a 16-bit PNG, a
    /// quantised normal map of up to 16 bits) move by at most half a 16-bit step. An error
    /// for an 8-bit texture or a value outside [0, 1].
    pub fn quantized_to_unorm16(mut self) -> crate::Result<Self> {
        if self.color_space != ColorSpace::Float {
            return Err(crate::Error::invalid("texture", format!("`{}` is not a float texture", self.name)));
        }
        if let Some(v) = self.rgba32f.iter().find(|v| !(0.0..=1.0).contains(*v)) {
            let msg = format!("`{}` holds {v}, outside the [0, 1] of a 16-bit UNORM texture", self.name);
            return Err(crate::Error::invalid("texture", msg));
        }
        self.rgba32f.iter_mut().for_each(|v| *v = round_unorm16(*v));
        self.unorm16 = true;
        Ok(self)
    }

    /// A cube map from six square faces of one size and colour space (order +X, −X, +Y, −Y,
    /// +Z, −Z).
    pub fn cube(name: impl Into<String>, faces: [Texture; 6]) -> crate::Result<Self> {
        let name = name.into();
        let (w, h, cs, unorm16) = (faces[0].width, faces[0].height, faces[0].color_space, faces[0].unorm16);
        let differs = |f: &Texture| f.width != w || f.height != h || f.color_space != cs || f.unorm16 != unorm16;
        if w != h || faces.iter().any(|f| differs(f) || f.layers != 1) {
            return Err(crate::Error::invalid(
                "cube map",
                format!("`{name}`: the six faces must be square 2D textures of one size and colour space"),
            ));
        }
        let mut rgba8 = Vec::new();
        let mut rgba32f = Vec::new();
        for f in faces {
            rgba8.extend(f.rgba8);
            rgba32f.extend(f.rgba32f);
        }
        Ok(Self {
            name,
            width: w,
            height: h,
            layers: 6,
            rgba8,
            rgba32f,
            color_space: cs,
            mips: MipRule::Average,
            unorm16,
        })
    }

    /// Bytes a texel takes on a GPU that filters `R16G16B16A16_UNORM`, sRGB maps stored as
    /// `storage` resolves: 8 for a 16-bit UNORM texture ([`Texture::unorm16`]), else its
    /// colour space's. (A device without that format, `DeviceInfo::unorm16_textures`, holds a
    /// 16-bit texture as RGBA32F: 16.)
    pub fn gpu_bytes_per_texel(&self, storage: SrgbStorage) -> u32 {
        if self.unorm16 { 8 } else { self.color_space.gpu_bytes_per_texel(storage) }
    }

    /// Whether this is a cube map.
    pub fn is_cube(&self) -> bool {
        self.layers == 6
    }

    /// A 1×1 texture of one texel; the closed-form tests use these.
    pub fn solid(name: impl Into<String>, texel: [u8; 4], color_space: ColorSpace) -> Self {
        Self {
            name: name.into(),
            width: 1,
            height: 1,
            layers: 1,
            rgba8: texel.to_vec(),
            rgba32f: Vec::new(),
            color_space,
            mips: MipRule::Average,
            unorm16: false,
        }
    }

    /// This normal map (stored in `encoding`) prepared for specular anti-aliasing: level 0's
    /// alpha set to 1 and its mip levels made by [`MipRule::NormalSpread`], so the alpha of a
    /// filtered lookup says how far the normals it averages spread. Already prepared, or a
    /// cube map (never a normal map): unchanged.
    pub fn with_normal_spread(mut self, encoding: NormalEncoding) -> Self {
        self.prepare_normal_spread(encoding);
        self
    }

    /// [`Texture::with_normal_spread`] in place.
    pub fn prepare_normal_spread(&mut self, encoding: NormalEncoding) {
        if self.mips == MipRule::NormalSpread(encoding) || self.is_cube() {
            return;
        }
        self.mips = MipRule::NormalSpread(encoding);
        self.rgba8.chunks_exact_mut(4).for_each(|t| t[3] = 255);
        self.rgba32f.chunks_exact_mut(4).for_each(|t| t[3] = 1.0);
    }

    /// The texel of layer 0 at integer coordinates (already wrapped into range by the caller,
    /// or wrapped here with repeat), decoded to linear RGBA.
    pub fn texel_linear(&self, x: i64, y: i64) -> [f64; 4] {
        let x = x.rem_euclid(self.width as i64) as usize;
        let y = y.rem_euclid(self.height as i64) as usize;
        self.layer_texel_linear(0, x, y)
    }

    /// The texel of `layer` (a cube's face) at in-range integer coordinates, decoded to
    /// linear RGBA.
    pub fn layer_texel_linear(&self, layer: u32, x: usize, y: usize) -> [f64; 4] {
        let i = ((layer as usize * self.height as usize + y) * self.width as usize + x) * 4;
        match self.color_space {
            ColorSpace::Float => std::array::from_fn(|c| self.rgba32f[i + c] as f64),
            ColorSpace::Linear => std::array::from_fn(|c| self.rgba8[i + c] as f64 / 255.0),
            ColorSpace::Srgb => std::array::from_fn(|c| {
                let v = self.rgba8[i + c] as f64 / 255.0;
                if c == 3 { v } else { crate::metrics::srgb_to_linear(v) }
            }),
        }
    }

    /// The raw RGBA8 texel of layer 0 at integer coordinates, wrapped (repeat).
    pub fn texel(&self, x: i64, y: i64) -> [u8; 4] {
        let x = x.rem_euclid(self.width as i64) as usize;
        let y = y.rem_euclid(self.height as i64) as usize;
        let i = (y * self.width as usize + x) * 4;
        [self.rgba8[i], self.rgba8[i + 1], self.rgba8[i + 2], self.rgba8[i + 3]]
    }
}

/// Triangle mesh in object space. Attributes are per vertex, `indices` three per triangle.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// For debug names and error messages.
    pub name: String,
    /// Object-space positions.
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position.
    pub normals: Vec<Vec3>,
    /// Texture coordinates, one per position (v = 0 is the first texture row).
    pub uvs: Vec<Vec2>,
    /// A second texture-coordinate set (light maps), one per position, or empty.
    pub uvs1: Vec<Vec2>,
    /// MikkTSpace tangents, `xyz` unit tangent and `w` = ±1 handedness, so that the
    /// bitangent is `w · cross(n, t)`. Empty until [`Mesh::with_tangents`] is called.
    pub tangents: Vec<Vec4>,
    /// Triangle list.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks the invariants the GPU and the reference rely on: matching attribute counts,
    /// in-range indices, finite values. Returns an error naming the mesh and the fault.
    pub fn validate(&self) -> crate::Result<()> {
        let n = self.positions.len();
        let fail = |m: String| Err(crate::Error::invalid("mesh", format!("`{}`: {m}", self.name)));
        if n == 0 || self.indices.is_empty() {
            return fail("has no triangles".into());
        }
        if self.normals.len() != n || self.uvs.len() != n {
            return fail(format!("{n} positions but {} normals and {} uvs", self.normals.len(), self.uvs.len()));
        }
        if !self.tangents.is_empty() && self.tangents.len() != n {
            return fail(format!("{n} positions but {} tangents", self.tangents.len()));
        }
        if !self.uvs1.is_empty() && self.uvs1.len() != n {
            return fail(format!("{n} positions but {} second-set uvs", self.uvs1.len()));
        }
        if !self.indices.len().is_multiple_of(3) {
            return fail(format!("{} indices is not a multiple of 3", self.indices.len()));
        }
        if let Some(i) = self.indices.iter().find(|&&i| i as usize >= n) {
            return fail(format!("index {i} out of range (0..{n})"));
        }
        let finite = self.positions.iter().all(|p| p.is_finite())
            && self.normals.iter().all(|v| v.is_finite())
            && self.uvs.iter().all(|v| v.is_finite());
        if !finite {
            return fail("has a non-finite position, normal or uv".into());
        }
        Ok(())
    }

    /// The normals shading uses, unit length (the GPU holds them as 16-bit unit vectors, so
    /// a longer or shorter normal cannot weigh more in the interpolation): the mesh's own,
    /// normalised where they are not unit length to within 1e-6, and a zero-length one (which
    /// no normalisation can turn into a direction) replaced by the area-weighted normal of the
    /// triangles around its vertex (or +Z where those have no area either). Borrowed when
    /// there is nothing to change, as for every mesh the loaders make.
    pub fn shading_normals(&self) -> std::borrow::Cow<'_, [Vec3]> {
        let bad = |n: &Vec3| n.length_squared() < 1e-24;
        let off_unit = |n: &Vec3| (n.length_squared() - 1.0).abs() > 2e-6;
        if !self.normals.iter().any(off_unit) {
            return std::borrow::Cow::Borrowed(&self.normals);
        }
        let mut sum = vec![Vec3::ZERO; self.positions.len()];
        for t in self.indices.chunks_exact(3) {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| i as usize);
            let area_normal = (self.positions[b] - self.positions[a]).cross(self.positions[c] - self.positions[a]);
            for v in [a, b, c] {
                sum[v] += area_normal;
            }
        }
        let fixed = self
            .normals
            .iter()
            .zip(sum)
            .map(|(n, s)| match (bad(n), off_unit(n)) {
                (true, _) => s.try_normalize().unwrap_or(Vec3::Z),
                (false, true) => n.normalize(),
                (false, false) => *n,
            })
            .collect();
        std::borrow::Cow::Owned(fixed)
    }

    /// Object-space axis-aligned bounds `(min, max)`.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.positions
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
    }
}

/// How a light's shadow map is filtered (a variant-key field: only the filters a scene uses
/// are compiled).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ShadowFilter {
    /// One lookup through the hardware compare sampler: 2×2 bilinear PCF.
    Hardware,
    /// What `size × size` hardware lookups one texel apart (3, 5 or 7) weigh: the
    /// `(size + 1)²` texels under them, each weighted by the sum of the lookups' bilinear
    /// weights on it, compared in 2×2 blocks (one gather each) against the receiver plane's
    /// depth at the block's centre.
    #[default]
    Pcf3,
    /// 5×5: 6×6 texels in 9 gathers.
    Pcf5,
    /// 7×7: 8×8 texels in 16 gathers.
    Pcf7,
    /// 16 lookups on a Poisson disk of radius 2.5 texels, rotated per pixel.
    Poisson,
}

impl ShadowFilter {
    /// Every filter with its scene-file name.
    pub const ALL: [(ShadowFilter, &'static str); 5] = [
        (ShadowFilter::Hardware, "hardware"),
        (ShadowFilter::Pcf3, "pcf3"),
        (ShadowFilter::Pcf5, "pcf5"),
        (ShadowFilter::Pcf7, "pcf7"),
        (ShadowFilter::Poisson, "poisson"),
    ];

    /// The scene-file name.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(f, _)| *f == self).map_or("?", |(_, n)| n)
    }

    /// Parses a scene-file name.
    pub fn parse(s: &str) -> crate::Result<Self> {
        Self::ALL.iter().find(|(_, n)| *n == s).map(|(f, _)| *f).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|(_, n)| *n).collect();
            crate::Error::invalid("shadow filter", format!("`{s}`; expected one of {}", names.join(", ")))
        })
    }
}

/// A light's shadow map: what it is rendered and filtered with. Biases are in shadow-map
/// texels, so they mean the same at every map size, cascade and distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shadow {
    /// Texels per side of each map (each cascade, each cube face): 16..=8192.
    pub size: u32,
    /// How lookups are filtered.
    pub filter: ShadowFilter,
    /// Slope-scaled depth bias: the receiver moves this many texels' worth of its own depth
    /// slope (`|∂z/∂u| + |∂z/∂v|` per texel) toward the light (≥ 1 keeps a 2×2 lookup on a
    /// plane clear of acne at every angle; the shadow's edge moves by about as many texels).
    pub bias_texels: f32,
    /// The lookup point moves this many texels along the surface normal.
    pub normal_offset_texels: f32,
    /// Cascades of a directional light's map (1..=4), split by a practical log/linear blend
    /// of the view range; 1 for spot and point lights.
    pub cascades: u32,
}

impl Default for Shadow {
    fn default() -> Self {
        Self { size: 2048, filter: ShadowFilter::default(), bias_texels: 1.5, normal_offset_texels: 1.0, cascades: 1 }
    }
}

impl Shadow {
    /// Checks the ranges; `i` names the light in the error.
    pub fn validate(&self, i: usize, directional: bool) -> crate::Result<()> {
        let bad = |m: String| Err(crate::Error::invalid("light", format!("light {i}: shadow {m}")));
        if !(16..=8192).contains(&self.size) {
            return bad(format!("size {} must be in 16..=8192", self.size));
        }
        let finite = self.bias_texels.is_finite() && self.normal_offset_texels.is_finite();
        if !finite || !(0.0..=64.0).contains(&self.bias_texels) || !(0.0..=64.0).contains(&self.normal_offset_texels) {
            return bad("bias_texels and normal_offset_texels must be in [0, 64]".into());
        }
        let max = if directional { 4 } else { 1 };
        if !(1..=max).contains(&self.cascades) {
            return bad(format!(
                "cascades {} must be in 1..={max} (cascades are for directional lights)",
                self.cascades
            ));
        }
        Ok(())
    }
}

/// A light source. Colours are linear RGB radiance already multiplied by intensity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// Parallel light travelling along `direction` (world space, need not be unit).
    Directional {
        /// Direction the light travels (from the light towards the scene).
        direction: Vec3,
        /// `L_d`, the diffuse radiance.
        diffuse: Vec3,
        /// `L_s`, the specular radiance.
        specular: Vec3,
        /// Its shadow map, when it casts shadows.
        shadow: Option<Shadow>,
    },
    /// A point light with the classic attenuation `1 / (k_c + k_l·d + k_q·d²)`.
    Point {
        /// World-space position (f64).
        position: DVec3,
        /// `L_d`.
        diffuse: Vec3,
        /// `L_s`.
        specular: Vec3,
        /// `(k_c, k_l, k_q)`.
        attenuation: Vec3,
        /// Its shadow map (a cube), when it casts shadows.
        shadow: Option<Shadow>,
    },
    /// A spot light: a point light limited to a cone, fading smoothly from `inner` to
    /// `outer` (half-angles, radians).
    Spot {
        /// World-space position (f64).
        position: DVec3,
        /// Direction of the cone's axis.
        direction: Vec3,
        /// `L_d`.
        diffuse: Vec3,
        /// `L_s`.
        specular: Vec3,
        /// `(k_c, k_l, k_q)`.
        attenuation: Vec3,
        /// Half-angle of full intensity.
        inner: f32,
        /// Half-angle beyond which the light is zero.
        outer: f32,
        /// Its shadow map, when it casts shadows.
        shadow: Option<Shadow>,
    },
}

impl Light {
    /// Its shadow settings, when it casts shadows.
    pub fn shadow(&self) -> Option<&Shadow> {
        match self {
            Light::Directional { shadow, .. } | Light::Point { shadow, .. } | Light::Spot { shadow, .. } => {
                shadow.as_ref()
            }
        }
    }

    /// The same light casting shadows with `shadow` (or not, with `None`).
    pub fn with_shadow(mut self, s: Option<Shadow>) -> Self {
        match &mut self {
            Light::Directional { shadow, .. } | Light::Point { shadow, .. } | Light::Spot { shadow, .. } => *shadow = s,
        }
        self
    }

    /// 0 directional, 1 point, 2 spot: the order lights are packed in the frame uniforms.
    pub fn kind_index(&self) -> usize {
        match self {
            Light::Directional { .. } => 0,
            Light::Point { .. } => 1,
            Light::Spot { .. } => 2,
        }
    }

    fn validate(&self, i: usize) -> crate::Result<()> {
        // A direction is normalised in f32: its squared length must neither vanish nor overflow.
        let direction_fault = |d: Vec3| {
            let l = d.length_squared();
            if !d.is_finite() {
                None // named below, with the light's other values
            } else if l == 0.0 {
                Some("direction is zero (or too short to normalise in f32)")
            } else if !l.is_finite() {
                Some("direction is too long to normalise in f32 (scale it down)")
            } else {
                None
            }
        };
        let bad = |m: &str| Err(crate::Error::invalid("light", format!("light {i}: {m}")));
        let finite = match *self {
            Light::Directional { direction, diffuse, specular, .. } => {
                if let Some(fault) = direction_fault(direction) {
                    return bad(fault);
                }
                direction.is_finite() && diffuse.is_finite() && specular.is_finite()
            }
            Light::Point { position, diffuse, specular, attenuation, .. } => {
                position.is_finite() && diffuse.is_finite() && specular.is_finite() && attenuation.is_finite()
            }
            Light::Spot { position, direction, diffuse, specular, attenuation, inner, outer, .. } => {
                if !(0.0..=outer).contains(&inner) || outer >= std::f32::consts::FRAC_PI_2 {
                    return bad("spot angles need 0 <= inner <= outer < 90 degrees");
                }
                if let Some(fault) = direction_fault(direction) {
                    return bad(fault);
                }
                position.is_finite()
                    && direction.is_finite()
                    && diffuse.is_finite()
                    && specular.is_finite()
                    && attenuation.is_finite()
            }
        };
        if !finite {
            return bad("has a non-finite value");
        }
        let (Light::Directional { diffuse, specular, .. }
        | Light::Point { diffuse, specular, .. }
        | Light::Spot { diffuse, specular, .. }) = *self;
        if diffuse.min_element() < 0.0 || specular.min_element() < 0.0 {
            return bad("colours and intensity must be non-negative");
        }
        if let Light::Point { attenuation, .. } | Light::Spot { attenuation, .. } = self {
            if attenuation.min_element() < 0.0 || attenuation.max_element() <= 0.0 {
                return bad("attenuation (k_c, k_l, k_q) must be >= 0 and not all zero");
            }
        }
        if let Some(s) = self.shadow() {
            s.validate(i, self.kind_index() == 0)?;
        }
        Ok(())
    }
}

/// A perspective camera looking from `eye` at `target`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// World-space position, f64: worlds far from the origin keep their precision (the GPU
    /// sees everything relative to the eye).
    pub eye: DVec3,
    /// World-space point looked at (f64).
    pub target: DVec3,
    /// World-space up hint.
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near plane distance (reversed-Z with an infinite far plane).
    pub near: f32,
}

impl Camera {
    /// A camera at `eye` looking at `target` (f32 positions), 45° vertical field of view,
    /// +Y up, near plane 0.1.
    pub fn looking_at(eye: Vec3, target: Vec3) -> Self {
        Self { eye: eye.as_dvec3(), target: target.as_dvec3(), up: Vec3::Y, fov_y: 45f32.to_radians(), near: 0.1 }
    }

    /// World → view matrix (right-handed, camera looks down −Z), in f64.
    pub fn view_f64(&self) -> DMat4 {
        DMat4::look_at_rh(self.eye, self.target, self.up.as_dvec3())
    }

    /// World → view matrix in f32 (for work that tolerates f32 world coordinates).
    pub fn view(&self) -> Mat4 {
        self.view_f64().as_mat4()
    }

    /// The unit view direction.
    pub fn forward(&self) -> Vec3 {
        (self.target - self.eye).normalize_or(DVec3::NEG_Z).as_vec3()
    }

    /// What is wrong with this camera, if anything: a degenerate view (eye = target, up along
    /// the view, non-finite values) or a field of view / near plane out of range.
    pub fn fault(&self) -> Option<&'static str> {
        let finite = self.eye.is_finite() && self.target.is_finite() && self.up.is_finite();
        let view = self.target - self.eye;
        // The view and its cross product with up must be finite too: eye and target 10³⁰⁸
        // apart overflow f64.
        let side = view.cross(self.up.as_dvec3());
        if !finite
            || !view.is_finite()
            || view.length_squared() == 0.0
            || !side.is_finite()
            || side.length_squared() == 0.0
        {
            return Some("camera: eye, target and up must be finite, eye ≠ target, up not along the view");
        }
        if !(self.fov_y > 0.0 && self.fov_y < std::f32::consts::PI && self.near > 0.0 && self.near.is_finite()) {
            return Some("camera: fov_deg must be in (0, 180) and near > 0");
        }
        None
    }

    /// View → clip for Vulkan: depth in [0, 1] with reversed Z (near → 1, infinity → 0),
    /// which spreads float precision evenly over distance. Y is flipped by the viewport.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_infinite_reverse_rh(self.fov_y, aspect, self.near)
    }
}

/// One mesh placed in the world with one material.
#[derive(Clone, Debug)]
pub struct Object {
    /// Shared geometry.
    pub mesh: Arc<Mesh>,
    /// Index into [`Scene::materials`].
    pub material: usize,
    /// Object → world, f64: a translation of 10⁶ + 0.3 stays exact (the GPU gets the
    /// transform relative to the eye, composed in f64).
    pub transform: DMat4,
    /// Drawn into the shadow maps of the lights that cast shadows.
    pub casts_shadows: bool,
    /// Darkened by those shadows (a sky dome or a light's own bulb would say no).
    pub receives_shadows: bool,
}

impl Object {
    /// `mesh` with `material` at `transform` (f32: see [`Object::new_f64`] for positions far
    /// from the origin), casting and receiving shadows.
    pub fn new(mesh: Arc<Mesh>, material: usize, transform: Mat4) -> Self {
        Self::new_f64(mesh, material, transform.as_dmat4())
    }

    /// [`Object::new`] with an f64 transform.
    pub fn new_f64(mesh: Arc<Mesh>, material: usize, transform: DMat4) -> Self {
        Self { mesh, material, transform, casts_shadows: true, receives_shadows: true }
    }
}

/// Everything needed to render one image.
#[derive(Clone, Debug)]
pub struct Scene {
    /// For stats and error messages.
    pub name: String,
    /// The view.
    pub camera: Camera,
    /// Light sources (at most [`MAX_LIGHTS`]).
    pub lights: Vec<Light>,
    /// `L_a`, the ambient light (linear RGB).
    pub ambient_light: Vec3,
    /// Clear colour (linear RGB).
    pub background: Vec3,
    /// Materials referenced by index from objects.
    pub materials: Vec<Material>,
    /// What to draw.
    pub objects: Vec<Object>,
    /// The environment cube map (set 0): reflected and refracted by materials that ask for
    /// it, and drawn as the background by the sky pass when `sky` is set.
    pub environment: Option<Arc<Texture>>,
    /// Draw the environment as the background (the sky pass).
    pub sky: bool,
    /// Maximum sampler anisotropy for mipmapped maps (1 = off).
    pub anisotropy: u32,
    /// Added to the level of detail of every mipmapped map (the samplers' `mipLodBias`), in
    /// levels; [`DEFAULT_LOD_BIAS`] unless a scene chooses, within ±[`MAX_LOD_BIAS`].
    pub lod_bias: f32,
    /// Let a material's gloss map, or its grey specular map, ride in the alpha of its diffuse
    /// map where that alpha is free (opaque texels, or the opaque alpha mode; a gloss map:
    /// else in its specular map's), so one texture fetch serves both
    /// (on by default; the render's `gloss-in-diffuse`, `gloss-in-specular` and
    /// `packed-specular` variants). A gloss texel packs exactly; a specular texel is stored
    /// linear in 8 bits rather than sRGB-encoded, at most half a step of 1/255 in `k_s`
    /// (docs/ACCURACY.md measures it against `truth`).
    pub pack_maps: bool,
    /// How the GPU stores sRGB colour maps ([`SrgbStorage`]; by default decoded once to
    /// 16-bit linear on a CPU device, where the sampler's decode is shader code, and 8-bit
    /// sRGB on a GPU).
    pub srgb_storage: SrgbStorage,
    /// Anti-alias the edges between the texels of maps with [`Filter::Nearest`] (on by
    /// default): such a map keeps its crisp texels, but a pixel across an edge between two
    /// blends them by how much of its footprint each covers — the box filter of the pixel,
    /// which is what `truth` averages — instead of taking the one under its centre, whose
    /// staircase and shimmer is one sample a pixel's aliasing. The bump and height maps keep
    /// their nearest texels (their slopes are their own differences). Off is plain
    /// `VK_FILTER_NEAREST`.
    pub texel_aa: bool,
    /// Problems the loader found in the input files that did not stop it (a missing MTL
    /// file, a texture replaced by a checker, …), `FILE[:LINE]: message` each; reported in
    /// the stats JSON. Empty for scenes built in code.
    pub warnings: Vec<String>,
}

/// Lights beyond this count are rejected; the frame uniform holds a fixed-size array.
pub const MAX_LIGHTS: usize = 8;

/// The level-of-detail bias of mipmapped maps: three quarters of a level finer than the
/// footprint's λ = log₂ ρ. The trilinear filter at λ spreads its tent over two texels of that
/// level, about twice the pixel's footprint, so at λ itself a map comes out blurrier than the
/// pixel's own average of the texture (what `truth`, supersampled, takes). Measured against
/// `truth` on every built-in scene at 256x192 (`lamina bench --sweep lod-bias=…`; the table in
/// docs/ACCURACY.md), the sum of FLIP means over the 29 scenes is 0.854 at 0, 0.733 at −0.5,
/// 0.711 at −0.75 and 0.706 at −1; −1 is ahead of −0.75 on 12 scenes by a hair and behind on
/// 10 (`diffuse`, `gloss`, `alpha-mask`, `alpha-blend` among them), and the finer the level
/// the more a moving texture can shimmer, which still images do not measure: so −0.75.
pub const DEFAULT_LOD_BIAS: f32 = -0.75;

/// The largest level-of-detail bias a scene may ask for, either way (Vulkan guarantees
/// `maxSamplerLodBias` ≥ 2; the samplers clamp to the device's).
pub const MAX_LOD_BIAS: f32 = 2.0;

/// Opens an input file (scene, OBJ, MTL, texture) for reading, refusing what is not a
/// regular file: `mtllib /dev/zero` would be read forever, and opening a named pipe waits
/// for a writer (so the check looks before it opens).
pub(crate) fn open_input(path: &std::path::Path) -> std::io::Result<std::fs::File> {
    if !std::fs::metadata(path)?.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a directory, device or pipe)",
        ));
    }
    std::fs::File::open(path)
}

/// [`open_input`], read whole.
pub(crate) fn read_input(path: &std::path::Path) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    open_input(path)?.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// What is wrong with `bias` as a level-of-detail bias, if anything: the one check the scene,
/// its file and the command line share.
pub fn lod_bias_fault(bias: f32) -> Option<String> {
    (!(bias.is_finite() && bias.abs() <= MAX_LOD_BIAS))
        .then(|| format!("lod_bias {bias} must be in -{MAX_LOD_BIAS}..={MAX_LOD_BIAS}"))
}

/// What is wrong with `t` as an object transform, if anything: the one check a scene and a
/// retained scene's updates share. A singular transform (a zero scale) has no normal matrix,
/// so shading would be NaN; and object transforms place, turn and scale, which the vertex
/// shaders (and the references) rely on by taking them as affine, the last row 0 0 0 1.
pub fn transform_fault(t: &DMat4) -> Option<String> {
    if !t.is_finite() || t.determinant().abs() < 1e-12 {
        return Some("a non-finite or singular (zero-scale) transform".into());
    }
    (t.row(3) != glam::DVec4::W).then(|| format!("a projective transform (last row {}, not 0 0 0 1)", t.row(3)))
}

impl Scene {
    /// A scene with `camera` and nothing else: no lights, no ambient light, a black
    /// background, no materials, objects or environment; anisotropy off. Builders start
    /// here and fill in what they need.
    pub fn new(name: impl Into<String>, camera: Camera) -> Self {
        Scene {
            name: name.into(),
            camera,
            lights: Vec::new(),
            ambient_light: Vec3::ZERO,
            background: Vec3::ZERO,
            materials: Vec::new(),
            objects: Vec::new(),
            environment: None,
            sky: false,
            anisotropy: 1,
            lod_bias: DEFAULT_LOD_BIAS,
            pack_maps: true,
            srgb_storage: SrgbStorage::Auto,
            texel_aa: true,
            warnings: Vec::new(),
        }
    }

    /// Turns specular anti-aliasing on or off for every material (a scene-wide quality
    /// setting, as a sweep sets it).
    pub fn set_specular_aa(&mut self, aa: SpecularAa) {
        self.materials.iter_mut().for_each(|m| m.set_specular_aa(aa));
    }

    /// Samples every map of every material with `filter` (a quality setting applied to a
    /// whole scene, as a sweep over filters does). Cube maps are unaffected.
    pub fn set_map_filter(&mut self, filter: Filter) {
        for map in self.materials.iter_mut().flat_map(|m| m.maps.iter_mut().flatten()) {
            map.filter = filter;
        }
    }

    /// For each material, whether some object draws with it.
    pub fn drawn_materials(&self) -> Vec<bool> {
        let mut drawn = vec![false; self.materials.len()];
        for o in &self.objects {
            if let Some(d) = drawn.get_mut(o.material) {
                *d = true;
            }
        }
        drawn
    }

    /// Checks references and counts before anything reaches the GPU.
    pub fn validate(&self) -> crate::Result<()> {
        if let Some(fault) = self.camera.fault() {
            return Err(crate::Error::invalid("scene", format!("`{}`: {fault}", self.name)));
        }
        if let Some(fault) = lod_bias_fault(self.lod_bias) {
            return Err(crate::Error::invalid("scene", format!("`{}`: {fault}", self.name)));
        }
        for (what, c) in [("ambient light", self.ambient_light), ("background", self.background)] {
            if !c.is_finite() || c.min_element() < 0.0 {
                let msg = format!("`{}`: {what} {c} must be finite and non-negative", self.name);
                return Err(crate::Error::invalid("scene", msg));
            }
        }
        if self.lights.len() > MAX_LIGHTS {
            return Err(crate::Error::invalid(
                "scene",
                format!("`{}` has {} lights; at most {MAX_LIGHTS} are supported", self.name, self.lights.len()),
            ));
        }
        for (i, l) in self.lights.iter().enumerate() {
            l.validate(i)?;
        }
        for m in &self.materials {
            m.validate()?;
        }
        if self.materials.iter().any(|m| m.environment.is_some()) && self.environment.is_none() {
            return Err(crate::Error::invalid(
                "scene",
                format!("`{}`: a material reflects or refracts the environment but the scene has none", self.name),
            ));
        }
        if let Some(env) = &self.environment {
            if !env.is_cube() {
                return Err(crate::Error::invalid("scene", format!("environment `{}` is not a cube map", env.name)));
            }
        }
        if self.sky && self.environment.is_none() {
            return Err(crate::Error::invalid("scene", format!("`{}`: sky = true needs an environment", self.name)));
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.material >= self.materials.len() {
                return Err(crate::Error::invalid(
                    "scene",
                    format!("object {i} uses material {} but there are {}", o.material, self.materials.len()),
                ));
            }
            if let Some(fault) = transform_fault(&o.transform) {
                return Err(crate::Error::invalid("scene", format!("object {i} has {fault}")));
            }
            o.mesh.validate()?;
            let m = &self.materials[o.material];
            if m.needs_uv1() && o.mesh.uvs1.is_empty() {
                return Err(crate::Error::invalid(
                    "scene",
                    format!("object {i}: material `{}` reads uv set 1 but mesh `{}` has none", m.name, o.mesh.name),
                ));
            }
            if m.needs_tangents() && o.mesh.tangents.is_empty() {
                return Err(crate::Error::invalid(
                    "scene",
                    format!(
                        "object {i}: material `{}` needs tangents but mesh `{}` has none (call Mesh::with_tangents)",
                        self.materials[o.material].name, o.mesh.name
                    ),
                ));
            }
        }
        Ok(())
    }
}
