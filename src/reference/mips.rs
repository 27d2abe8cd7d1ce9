//! Mip selection for the `match` reference: the same mip chains the GPU samples, chosen by
//! the Vulkan level-of-detail formula from a pixel's footprint, read trilinearly.
//!
//! The chains come from [`crate::scene::mipmap::chain`], the very bytes uploaded to the GPU
//! image, in the storage the renderer gives sRGB colour maps on llvmpipe (a CPU device:
//! [`SrgbStorage::Linear16`] unless the scene asks otherwise) and read the way llvmpipe's
//! sampler reads them: 16-bit linear texels as stored, 8-bit sRGB ones decoded before
//! filtering through its fitted cubic ([`gpu_srgb_to_linear`], level 0 too); 8-bit UNORM maps
//! filtered in its 8-bit fixed point (`fixed_point`), everything else in float. The
//! scale factor is ρ = max(‖∂uv/∂x · size‖, ‖∂uv/∂y · size‖) (the Vulkan specification's
//! isotropic ρ), λ = log₂ ρ clamped to the chain — with log₂ as llvmpipe takes it,
//! ½ fastlog₂ ρ² (piecewise linear between powers of two, see `fast_log2`): the spec
//! leaves the approximation to the implementation, and exact log₂ costs 0.5–3.5 dB against
//! the GPU — and with `mipmapMode` LINEAR the result is the bilinear sample of level ⌊λ⌋
//! blended with level ⌊λ⌋ + 1 by the fraction of λ; λ ≤ 0 magnifies: bilinear at level 0.
//! Cube maps ([`Mips::sample_cube`]) take the level per pixel from their face coordinates'
//! derivatives, as llvmpipe does.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DVec2, DVec3, DVec4};

use super::{sample_map, wrap_coord};
use crate::scene::{ColorSpace, Filter, Scene, SrgbStorage, Texture, TextureMap, Wrap, mipmap, storage};

/// One level after level 0, decoded to linear RGBA (a cube's six faces one after another).
struct Level {
    width: u32,
    height: u32,
    texels: Vec<[f32; 4]>,
}

/// The mip chains of every mipmapped 2D map of a scene, by texture, and level 0 of every sRGB
/// texture decoded as the GPU decodes it ([`gpu_srgb_to_linear`]).
pub struct Mips {
    chains: HashMap<usize, Vec<Level>>,
    base: HashMap<usize, Level>,
    /// The scene's level-of-detail bias (the 2D maps' samplers' `mipLodBias`, as the
    /// renderer sets it: in 1/256 levels, within ±`MAX_LOD_BIAS`).
    lod_bias: f64,
    /// The scene's [`Scene::texel_aa`]: nearest maps read through [`Mips::sample_smooth`].
    pub(crate) texel_aa: bool,
}

impl Mips {
    /// Builds (or reads from the disk cache, as the renderer does) the chain of every texture
    /// a mipmapped map of `scene` samples.
    pub fn of(scene: &Scene) -> Mips {
        // llvmpipe is a CPU device: what the renderer stores there.
        let storage = scene.srgb_storage.resolve(true);
        let decode_base = |tex: &Texture| decode_base(tex, storage);
        let decode_chain = |tex: &Texture| decode_chain(tex, storage);
        let (mut chains, mut base) = (HashMap::new(), HashMap::new());
        for m in &scene.materials {
            for kind in crate::scene::MapKind::ALL {
                let Some(map) = m.map(kind) else { continue };
                let tex = &map.texture;
                if tex.color_space == ColorSpace::Srgb {
                    base.entry(key(tex)).or_insert_with(|| decode_base(tex));
                }
                if !map.filter.uses_mips() || tex.is_cube() {
                    continue;
                }
                chains.entry(key(tex)).or_insert_with(|| decode_chain(tex));
            }
        }
        if let Some(env) = scene.environment.as_ref().filter(|e| e.color_space == ColorSpace::Srgb) {
            base.entry(key(env)).or_insert_with(|| decode_base(env));
        }
        // The environment cube is always mipmapped and read trilinearly (CUBE_SAMPLER).
        if let Some(env) =
            scene.environment.as_ref().filter(|_| scene.materials.iter().any(|m| m.environment.is_some()))
        {
            chains.entry(key(env)).or_insert_with(|| decode_chain(env));
        }
        let lod_bias = f64::from((scene.lod_bias * 256.0).round()) / 256.0;
        let max = f64::from(crate::scene::MAX_LOD_BIAS);
        Mips { chains, base, lod_bias: lod_bias.clamp(-max, max), texel_aa: scene.texel_aa }
    }

    /// The cube `tex` along `dir`, trilinearly at the level llvmpipe selects for a pixel
    /// whose direction changes by `d = (∂dir/∂x, ∂dir/∂y)` (the differences within its own
    /// row and column of the 2×2 quad): each pixel's own face and face coordinates
    /// `s = ½ s_c/|m_a| + ½`, their derivatives `∂s = ½ (∂s_c − s_c ∂m_a/m_a)/m_a` (the
    /// quotient rule on the direction's derivatives, mapped like the direction),
    /// ρ² = max(W²(s_x² + t_x²), W²(s_y² + t_y²)) and λ = ½ fastlog₂ ρ² (gallivm's
    /// piecewise-linear log₂, exact at powers of two), filtered across the faces' edges as the
    /// GPU's seamless filter does (`cube_bilinear`).
    pub fn sample_cube(&self, tex: &Texture, dir: DVec3, d: [DVec3; 2]) -> DVec3 {
        let level0 = || self.cube_level0(tex, dir);
        let Some(levels) = self.chains.get(&(tex as *const Texture as usize)) else { return level0() };
        let Some(face) = super::cube_face(dir) else { return level0() };
        let (sc, tc, ma) = face.coords(dir);
        let deriv = |dv: DVec3| {
            let (dsc, dtc, dma) = face.coords(dv);
            DVec2::new(0.5 * (dsc - sc * dma / ma) / ma, 0.5 * (dtc - tc * dma / ma) / ma)
        };
        let size = tex.width as f64;
        let rho2 = ((deriv(d[0]) * size).length_squared()).max((deriv(d[1]) * size).length_squared());
        if !rho2.is_finite() || rho2 <= 1.0 || levels.is_empty() {
            return level0();
        }
        let lambda = (0.5 * fast_log2(rho2)).min(levels.len() as f64);
        let st = DVec2::new(0.5 * sc / ma.abs() + 0.5, 0.5 * tc / ma.abs() + 0.5);
        let at = |level: usize| {
            if level == 0 {
                return level0();
            }
            let l = &levels[level - 1];
            let n = l.width as i64;
            let texel = |face: u32, x: i64, y: i64| {
                DVec4::from_array(l.texels[((face as i64 * n + y) * n + x) as usize].map(f64::from))
            };
            super::cube_bilinear(face, st, n, texel).truncate()
        };
        let lo = lambda.floor() as usize;
        let frac = lambda - lo as f64;
        if frac == 0.0 || lo == levels.len() { at(lo) } else { at(lo).lerp(at(lo + 1), frac) }
    }

    /// `map` at `uv` (transformed) with the footprint `d = (∂uv/∂x, ∂uv/∂y)` and λ biased by
    /// the scene's `lod_bias`: trilinearly,
    /// or at the nearest level for the `…MipmapNearest` filters (the Vulkan spec's
    /// `d' = ⌈λ + ½⌉ − 1`), texels nearest or bilinear as the filter says.
    pub fn sample(&self, map: &TextureMap, uv: DVec2, d: [DVec2; 2]) -> DVec4 {
        let tex = &map.texture;
        let Some(levels) = self.chains.get(&key(tex)) else { return self.level0(map, uv) };
        let size = DVec2::new(tex.width as f64, tex.height as f64);
        // llvmpipe takes ρ² (no square root) and a non-finite ρ as 0.
        let rho2 = (d[0] * size).length_squared().max((d[1] * size).length_squared());
        // The sampler's bias is added before the clamps and before the choice between
        // magnification (λ ≤ 0: level 0) and minification.
        let lambda = if rho2.is_finite() { 0.5 * fast_log2(rho2) + self.lod_bias } else { f64::NEG_INFINITY };
        if lambda.is_nan() || lambda <= 0.0 || levels.is_empty() {
            return self.level0(map, uv);
        }
        let lambda = lambda.min(levels.len() as f64);
        let nearest_level = || ((lambda + 0.5).ceil() - 1.0).clamp(0.0, levels.len() as f64) as usize;
        let lo = lambda.floor() as usize;
        let frac = lambda - lo as f64;
        if fixed_point(map) {
            let at = |level: usize| {
                if level == 0 {
                    level0_fixed(map, uv)
                } else {
                    let l = &levels[level - 1];
                    fixed_level(uv, l.width, l.height, map, |x, y| {
                        l.texels[(y * l.width as i64 + x) as usize].map(|v| (f64::from(v) * 255.0).round() as i64)
                    })
                }
            };
            let texel = if !map.filter.linear_mips() {
                at(nearest_level())
            } else if lo == levels.len() {
                at(lo)
            } else {
                // The level weight in 8 bits too (truncated), even where it is 0.
                lerp8(at(lo), at(lo + 1), (frac * 256.0) as i64)
            };
            return unorm8(texel);
        }
        let at =
            |level: usize| if level == 0 { self.level0(map, uv) } else { level_sample(&levels[level - 1], map, uv) };
        if !map.filter.linear_mips() {
            return at(nearest_level());
        }
        if frac == 0.0 || lo == levels.len() { at(lo) } else { at(lo).lerp(at(lo + 1), frac) }
    }
}

/// Whether llvmpipe filters `map` in 8-bit fixed point — its "AoS" sampling path, taken for
/// 8-bit UNORM textures (lamina's linear colour space; sRGB and float textures take the float
/// path) with repeat or clamp-to-edge wrapping and no anisotropy. The texel coordinate is
/// 24.8 fixed point (`trunc(u · size · 256) − 128`), the bilinear weights its low 8 bits, the
/// level weight `⌊frac(λ) · 256⌋`, and every blend, within a level and between two, is
/// `a + ⌊((b − a) · w + 128) / 256⌋` on the 8-bit values (x86's rounding `pmulhrsw`, which
/// gallivm uses where the CPU has it), the result an 8-bit value again. Not modelled, the
/// `specular-aa` scene's mipmapped normal maps are 45.6 dB from the GPU; modelled, 56 dB
/// (and the GPU with `GALLIVM_PERF=no_aos_sampling` is 61 dB from the float model).
pub(crate) fn fixed_point(map: &TextureMap) -> bool {
    map.texture.color_space == ColorSpace::Linear
        && !map.texture.is_cube()
        && map.filter.linear_texels()
        && map.filter != Filter::Anisotropic
        && matches!(map.wrap, Wrap::Repeat | Wrap::ClampToEdge)
}

impl Mips {
    /// Nearest `map` at `uv` with its texel edges anti-aliased as `glsl/surface.glsl`'s
    /// `smooth_texel_uv` does, `d` the shader's `(dFdx, dFdy)` of `uv`: in texel units `t`,
    /// `t' = e + clamp((t − e) / fwidth, −½, ½)` with `e = ⌊t + ½⌋` the nearest edge and
    /// `fwidth = |∂t/∂x| + |∂t/∂y|`, read bilinearly at level 0 (the sampler the renderer
    /// gives such a map).
    pub(crate) fn sample_smooth(&self, map: &TextureMap, uv: DVec2, d: [DVec2; 2]) -> DVec4 {
        let tex = &map.texture;
        let size = DVec2::new(tex.width as f64, tex.height as f64);
        let t = uv * size;
        let edge = (t + 0.5).floor();
        // f32 in the shader: the footprint's floor of 2⁻¹⁶ texels keeps a flat one finite.
        let fwidth = ((d[0] * size).abs() + (d[1] * size).abs()).max(DVec2::splat(1.0 / 65536.0));
        let moved = edge + ((t - edge) / fwidth).clamp(DVec2::splat(-0.5), DVec2::splat(0.5));
        let bilinear = TextureMap { filter: Filter::Linear, ..map.clone() };
        self.level0(&bilinear, moved / size)
    }

    /// `map` at level 0 as the GPU's sampler reads it: in fixed point where llvmpipe filters
    /// so ([`fixed_point`]), an sRGB texture through the GPU's decode, else [`sample_map`].
    pub(crate) fn level0(&self, map: &TextureMap, uv: DVec2) -> DVec4 {
        if fixed_point(map) {
            return unorm8(level0_fixed(map, uv));
        }
        match self.base.get(&key(&map.texture)) {
            Some(l) => level_sample(l, map, uv),
            None => sample_map(map, uv),
        }
    }

    /// The cube `tex` along `dir` at level 0, through the GPU's sRGB decode where it is sRGB.
    pub(crate) fn cube_level0(&self, tex: &Texture, dir: DVec3) -> DVec3 {
        let Some(l) = self.base.get(&(tex as *const Texture as usize)) else { return super::sample_cube(tex, dir) };
        let Some(face) = super::cube_face(dir) else { return DVec3::ZERO };
        let (sc, tc, ma) = face.coords(dir);
        let n = l.width as i64;
        let texel = |face: u32, x: i64, y: i64| {
            DVec4::from_array(l.texels[((face as i64 * n + y) * n + x) as usize].map(f64::from))
        };
        super::cube_bilinear(face, DVec2::new(0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)), n, texel).truncate()
    }
}

/// llvmpipe's sRGB decode (gallivm's `lp_build_srgb_to_linear`): not the exact curve but
/// `b/(12.6·255)` up to byte 15 and `0.0023 + 0.0030 t + 0.6935 t² + 0.3012 t³` (t = b/255)
/// above, within ±0.35 of a step of the exact one. Through it, the GPU's own textures put
/// `match` 7–14× closer to the GPU in FLIP on textured scenes than the exact decode.
pub fn gpu_srgb_to_linear(b: u8) -> f64 {
    let s = f64::from(b);
    if s <= 15.0 {
        s / (12.6 * 255.0)
    } else {
        let t = s / 255.0;
        0.0023 + t * (0.0030 + t * (0.6935 + t * 0.3012))
    }
}

/// Level 0 of an sRGB texture (every layer), as the GPU reads it in `storage`.
fn decode_base(tex: &Texture, storage: SrgbStorage) -> Level {
    let texels = tex.rgba8.chunks_exact(4).map(|b| srgb_texel(b, storage)).collect();
    Level { width: tex.width, height: tex.height, texels }
}

/// One sRGB texel's bytes as the GPU's sampler reads them (alpha is linear): stored as 8-bit
/// sRGB, decoded by the sampler's fitted cubic; stored as 16-bit linear, the exact decode
/// rounded to 16 bits ([`storage::linear16`]), which llvmpipe filters in float.
fn srgb_texel(b: &[u8], storage: SrgbStorage) -> [f32; 4] {
    std::array::from_fn(|c| match c {
        3 => f32::from(b[3]) / 255.0,
        _ if storage == SrgbStorage::Linear16 => f32::from(storage::linear16(b[c])) / 65535.0,
        _ => gpu_srgb_to_linear(b[c]) as f32,
    })
}

fn level0_fixed(map: &TextureMap, uv: DVec2) -> [i64; 4] {
    let tex = &map.texture;
    fixed_level(uv, tex.width, tex.height, map, |x, y| tex.texel(x, y).map(i64::from))
}

/// One level's bilinear filter in 8-bit fixed point; `at(x, y)` gives a texel's 8-bit values
/// at wrapped coordinates.
fn fixed_level(uv: DVec2, w: u32, h: u32, map: &TextureMap, at: impl Fn(i64, i64) -> [i64; 4]) -> [i64; 4] {
    let (w, h) = (i64::from(w), i64::from(h));
    // Repeat and clamp-to-edge always give a texel.
    let texel = |x: i64, y: i64| at(wrap_coord(x, w, map.wrap).unwrap_or(0), wrap_coord(y, h, map.wrap).unwrap_or(0));
    // 24.8 fixed point, truncated toward zero, half a texel off: the integer part by an
    // arithmetic shift, the weight the low 8 bits.
    let fixed = |c: f64, n: i64| {
        let f = (c * (n * 256) as f64) as i64 - 128;
        (f >> 8, f & 255)
    };
    let ((x0, wx), (y0, wy)) = (fixed(uv.x, w), fixed(uv.y, h));
    let row = |y: i64| lerp8(texel(x0, y), texel(x0 + 1, y), wx);
    lerp8(row(y0), row(y0 + 1), wy)
}

/// gallivm's 8-bit lerp with pre-scaled weights: `a + ⌊(b − a) · w / 256⌋`, per channel.
fn lerp8(a: [i64; 4], b: [i64; 4], w: i64) -> [i64; 4] {
    std::array::from_fn(|c| a[c] + (((b[c] - a[c]) * w + 128) >> 8))
}

fn unorm8(v: [i64; 4]) -> DVec4 {
    DVec4::from_array(v.map(|c| c as f64 / 255.0))
}

fn key(tex: &Arc<Texture>) -> usize {
    Arc::as_ptr(tex) as usize
}

/// gallivm's `lp_build_fast_log2`: for x = m·2^E with m in [1, 2), E + (m − 1) — the
/// piecewise-linear log₂ llvmpipe takes λ from (exact at powers of two, at most 0.086 low
/// between them).
pub(crate) fn fast_log2(x: f64) -> f64 {
    let (m, e) = frexp(x);
    e as f64 + (m - 1.0)
}

/// `x = m · 2^e` with m in [1, 2), for positive normal `x`.
fn frexp(x: f64) -> (f64, i32) {
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i32 - 1023;
    let m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    (m, e)
}

fn decode_chain(tex: &Texture, storage: SrgbStorage) -> Vec<Level> {
    mipmap::chain(tex)
        .into_iter()
        .enumerate()
        .map(|(i, bytes)| {
            let (width, height) = ((tex.width >> (i + 1)).max(1), (tex.height >> (i + 1)).max(1));
            let n = (width * height * tex.layers) as usize;
            let texels = match tex.color_space {
                ColorSpace::Float => (0..n)
                    .map(|t| {
                        std::array::from_fn(|c| {
                            f32::from_le_bytes(bytes[16 * t + 4 * c..16 * t + 4 * c + 4].try_into().unwrap_or([0; 4]))
                        })
                    })
                    .collect(),
                ColorSpace::Linear => {
                    (0..n).map(|t| std::array::from_fn(|c| bytes[4 * t + c] as f32 / 255.0)).collect()
                }
                ColorSpace::Srgb => bytes[..4 * n].chunks_exact(4).map(|b| srgb_texel(b, storage)).collect(),
            };
            Level { width, height, texels }
        })
        .collect()
}

/// One level, bilinear or nearest as the map's filter says, with its wrap mode at the
/// level's size; the border is opaque black.
fn level_sample(level: &Level, map: &TextureMap, uv: DVec2) -> DVec4 {
    let (w, h) = (level.width as i64, level.height as i64);
    let at = |x: i64, y: i64| match (wrap_coord(x, w, map.wrap), wrap_coord(y, h, map.wrap)) {
        (Some(x), Some(y)) => DVec4::from_array(level.texels[(y * w + x) as usize].map(f64::from)),
        _ => DVec4::new(0.0, 0.0, 0.0, 1.0),
    };
    if !map.filter.linear_texels() {
        return at((uv.x * w as f64).floor() as i64, (uv.y * h as f64).floor() as i64);
    }
    super::bilinear(uv, w, h, at)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::{Mat4, Vec2, Vec3};

    use crate::reference::{Mode, render_mode};
    use crate::scene::{
        Camera, ColorSpace, MapKind, Material, Object, Scene, Texture, TextureMap, UvTransform, shapes,
    };

    /// A quad that exactly fills a 64×64 view, perpendicular to it, textured with a 256² checker
    /// of one-texel cells: every pixel covers 4×4 texels, so ρ = 4, λ = 2 exactly, and level 2
    /// of the chain is the checker's average, one grey.
    fn checker_quad() -> Scene {
        let d = 3.0f32;
        let size = 2.0 * d * (22.5f32).to_radians().tan();
        let texels: Vec<u8> = (0..256 * 256)
            .flat_map(|i| if (i % 256 + i / 256) % 2 == 0 { [255, 255, 255, 255] } else { [0, 0, 0, 255] })
            .collect();
        let checker = Arc::new(Texture::new("checker", 256, 256, texels, ColorSpace::Srgb).unwrap());
        let mut scene = Scene::new("checker", Camera::looking_at(Vec3::new(0.0, 0.0, d), Vec3::ZERO));
        let mut glow = Material { diffuse_color: Vec3::ZERO, emission_color: Vec3::ONE, ..Material::named("glow") };
        // Half a texel over: the pixel centres land on texel centres, not between two texels.
        let offset = UvTransform { offset: Vec2::splat(0.5 / 256.0), ..UvTransform::default() };
        glow.set_map(MapKind::Emission, Some(TextureMap::new(checker).transform(offset)));
        scene.materials.push(glow);
        let quad = shapes::quad("q", size, size, Vec2::ONE);
        scene.objects.push(Object::new(Arc::new(quad), 0, Mat4::IDENTITY));
        scene
    }

    #[test]
    fn match_adds_the_scene_s_lod_bias_to_the_level() {
        // 4×4-texel cells, no offset: at ρ = 4 level 2 is the checker one texel a pixel (pure
        // black and white at the pixel centres), level 3 its grey average; so the bias +0.5
        // reads them half and half (0.25, 0.75) and +1 reads level 3 (0.5).
        let mut scene = checker_quad();
        let texels: Vec<u8> = (0..256 * 256)
            .flat_map(|i| if ((i % 256) / 4 + (i / 256) / 4) % 2 == 0 { [255; 4] } else { [0, 0, 0, 255] })
            .collect();
        let cells = Arc::new(Texture::new("cells", 256, 256, texels, ColorSpace::Srgb).unwrap());
        scene.materials[0].set_map(MapKind::Emission, Some(TextureMap::new(cells)));
        for (bias, want) in [(0.0, [0.0, 1.0]), (0.5, [0.25, 0.75]), (1.0, [0.5, 0.5])] {
            scene.lod_bias = bias;
            let matched = render_mode(&scene, 64, 64, Mode::Match, 1).unwrap();
            for c in &matched.linear {
                let off = want.iter().map(|w| (c.x - w).abs()).fold(f64::MAX, f64::min);
                assert!(off < 0.012, "bias {bias}: {c} vs {want:?}");
            }
        }
    }

    #[test]
    fn match_reads_the_level_the_footprint_selects() {
        let scene = checker_quad();
        let matched = render_mode(&scene, 64, 64, Mode::Match, 1).unwrap();
        // Level 2 of black and white, averaged in linear light (through 8-bit sRGB levels).
        for c in &matched.linear {
            assert!((c.x - 0.5).abs() < 0.01, "{c}");
        }
        // Level 0 at the pixel centres is the checker itself, not its average.
        let level0 = render_mode(&scene, 64, 64, Mode::Truth, 1).unwrap();
        let spread = level0.linear.iter().map(|c| (c.x - 0.5).abs()).fold(0.0, f64::max);
        assert!(spread > 0.2, "level 0 spread {spread}");
        // Truth integrates the unfiltered checker over the pixel: its mean, too.
        let truth = render_mode(&scene, 64, 64, Mode::Truth, 64).unwrap();
        for c in &truth.linear {
            assert!((c.x - 0.5).abs() < 0.02, "{c}");
        }
    }

    /// gallivm's log₂ is exact at powers of two and at most 1 − (1 + ln ln 2)/ln 2 ≈ 0.0861
    /// below log₂ between them (at m = 1/ln 2).
    #[test]
    fn fast_log2_is_exact_at_powers_of_two_and_piecewise_linear_between() {
        use super::fast_log2;
        for e in -20..=20 {
            let x = 2f64.powi(e);
            assert_eq!(fast_log2(x), e as f64);
        }
        let bound = 1.0 - (1.0 + std::f64::consts::LN_2.ln()) / std::f64::consts::LN_2;
        let mut worst = 0.0f64;
        for i in 0..10_000 {
            let x = 0.37 * 1.0007f64.powi(i);
            let err = x.log2() - fast_log2(x);
            assert!((-1e-12..=bound + 1e-12).contains(&err), "x {x}: error {err}");
            worst = worst.max(err);
        }
        assert!(worst > 0.99 * bound, "worst {worst} of {bound}");
        let m = 1.0 / std::f64::consts::LN_2;
        assert!((m.log2() - fast_log2(m) - bound).abs() < 1e-12);
    }

    /// A cube whose faces are a one-texel checker: level 0 is black or white at a texel
    /// centre, every level after it the same grey. The level follows from the direction's
    /// derivatives by the face mapping's quotient rule, checked at closed-form points.
    #[test]
    fn cube_level_follows_the_face_coordinates_derivatives() {
        let n = 64u32;
        let face = || {
            let texels: Vec<u8> = (0..n * n)
                .flat_map(|i| if (i % n + i / n).is_multiple_of(2) { [255, 255, 255, 255] } else { [0, 0, 0, 255] })
                .collect();
            Texture::new("checker", n, n, texels, ColorSpace::Srgb).unwrap()
        };
        let cube = Texture::cube("cube", std::array::from_fn(|_| face())).unwrap();
        let mips = super::Mips {
            chains: [(
                &cube as *const Texture as usize,
                super::decode_chain(&cube, super::SrgbStorage::Auto.resolve(true)),
            )]
            .into(),
            base: Default::default(),
            lod_bias: 0.0,
            texel_aa: false,
        };
        // The +z face's texel (32, 32) centre: s = (x + 1)/2 = 32.5/64 and t = (1 − y)/2.
        let dir = glam::DVec3::new(1.0 / 64.0, -1.0 / 64.0, 1.0);
        let level0 = mips.sample_cube(&cube, dir, [glam::DVec3::ZERO; 2]).x;
        assert!(!(1e-6..=1.0 - 1e-6).contains(&level0), "level 0 texel {level0}");
        // ∂s = ½ ∂x / m_a at m_a = 1: ρ = 64 · ½ · ⅛ = 4, λ = 2: the grey.
        let d = glam::DVec3::new(0.125, 0.0, 0.0);
        let grey = mips.sample_cube(&cube, dir, [d, glam::DVec3::ZERO]).x;
        assert!((grey - 0.5).abs() < 0.01, "level 2 {grey}");
        // Along the direction itself the face coordinates do not move (∂s_c/m_a = s_c ∂m_a/m_a²):
        // ρ = 0, level 0, however long the derivative.
        let radial = mips.sample_cube(&cube, dir, [dir * 0.5, dir * -0.25]).x;
        assert_eq!(radial, level0);
        // ρ just under 1 magnifies: level 0 again.
        let fine = mips.sample_cube(&cube, dir, [glam::DVec3::new(0.03, 0.0, 0.0), glam::DVec3::ZERO]).x;
        assert_eq!(fine, level0);
    }

    /// Six solid faces: across an edge the filter blends the two faces it joins, and at a
    /// corner the three faces that meet there in equal parts (the missing fourth tap's weight
    /// shared out), at level 0 and through the mip chain alike.
    #[test]
    fn cube_filtering_crosses_edges_and_shares_out_corners() {
        let value = |k: usize| (40 * k + 10) as f64 / 255.0;
        let faces = std::array::from_fn(|k| {
            let texels = [(40 * k + 10) as u8, 0, 0, 255].repeat(16);
            Texture::new(format!("face {k}"), 4, 4, texels, ColorSpace::Linear).unwrap()
        });
        let cube = Texture::cube("faces", faces).unwrap();
        let mips = super::Mips {
            chains: [(
                &cube as *const Texture as usize,
                super::decode_chain(&cube, super::SrgbStorage::Auto.resolve(true)),
            )]
            .into(),
            base: Default::default(),
            lod_bias: 0.0,
            texel_aa: false,
        };
        let (px, py, pz) = (value(0), value(2), value(4));
        // (1, 0, 1) lies on the +z face's edge with +x (ties go to z): s = 1.
        let edge = crate::reference::sample_cube(&cube, glam::DVec3::new(1.0, 0.0, 1.0)).x;
        assert!((edge - (px + pz) / 2.0).abs() < 1e-12, "edge {edge}");
        let corner = crate::reference::sample_cube(&cube, glam::DVec3::ONE).x;
        assert!((corner - (px + py + pz) / 3.0).abs() < 1e-12, "corner {corner}");
        // Level 1 (2² a face, solid too) through the footprint: ρ = 4 · ½ · 1 = 2, λ = 1.
        let d = [glam::DVec3::new(1.0, 0.0, 0.0), glam::DVec3::ZERO];
        let coarse = mips.sample_cube(&cube, glam::DVec3::ONE, d).x;
        assert!((coarse - (px + py + pz) / 3.0).abs() < 1e-6, "level 1 corner {coarse}");
        // Well inside a face, its own colour alone.
        let inside = crate::reference::sample_cube(&cube, glam::DVec3::new(0.1, -0.2, -1.0)).x;
        assert!((inside - value(5)).abs() < 1e-12, "inside {inside}");
    }

    /// The 8-bit filter by hand: texels 10 and 200 two apart, a weight of 1/256 (the fixed-point
    /// coordinate 129/512 · 2 · 256 − 128 = 1) gives 10 + ⌊(190 + 128)/256⌋ = 11, where the
    /// float filter gives 10.74 and a truncating lerp 10; an sRGB texture is filtered in float.
    #[test]
    fn unorm8_maps_are_filtered_in_fixed_point_as_llvmpipe_filters_them() {
        let texels = vec![10, 0, 0, 255, 200, 0, 0, 255];
        let linear = Arc::new(Texture::new("two", 2, 1, texels.clone(), ColorSpace::Linear).unwrap());
        let map = TextureMap { filter: crate::scene::Filter::Linear, ..TextureMap::new(linear) };
        let uv = glam::DVec2::new(129.0 / 512.0, 0.5);
        assert!(super::fixed_point(&map));
        let none = super::Mips { chains: Default::default(), base: Default::default(), lod_bias: 0.0, texel_aa: false };
        assert_eq!(none.level0(&map, uv).x, 11.0 / 255.0);
        // A weight of 100/256 with a falling edge: 200 + ⌊(−190 · 100 + 128)/256⌋ = 200 − 74.
        let falling =
            Arc::new(Texture::new("down", 2, 1, vec![200, 0, 0, 255, 10, 0, 0, 255], ColorSpace::Linear).unwrap());
        let falling = TextureMap { filter: crate::scene::Filter::Linear, ..TextureMap::new(falling) };
        assert_eq!(none.level0(&falling, glam::DVec2::new(228.0 / 512.0, 0.5)).x, 126.0 / 255.0);
        let srgb = Arc::new(Texture::new("two", 2, 1, texels, ColorSpace::Srgb).unwrap());
        let srgb = TextureMap { filter: crate::scene::Filter::Linear, ..TextureMap::new(srgb) };
        assert!(!super::fixed_point(&srgb));
        assert_eq!(none.level0(&srgb, uv), crate::reference::sample_map(&srgb, uv));
    }

    /// llvmpipe's sRGB decode by hand: the linear segment b/(12.6·255) to byte 15, the cubic
    /// above it, 1 at 255, and every byte within 0.35 of a step of itself when encoded back
    /// exactly; the sRGB textures of `match` go through it, level 0 and the chain alike.
    #[test]
    fn the_gpu_srgb_decode_is_the_fitted_cubic() {
        use super::gpu_srgb_to_linear as fit;
        assert_eq!(fit(0), 0.0);
        assert_eq!(fit(15), 15.0 / (12.6 * 255.0));
        assert!((fit(255) - 1.0).abs() < 1e-12);
        let t = 128.0 / 255.0;
        assert_eq!(fit(128), 0.0023 + t * (0.0030 + t * (0.6935 + t * 0.3012)));
        let mut off = 0.0f64;
        for b in 0..=255u8 {
            let back = crate::metrics::linear_to_srgb(fit(b)) * 255.0;
            off = off.max((back - f64::from(b)).abs());
        }
        assert!(off < 0.35 && off > 0.3, "{off}");
        // A mipmapped sRGB map's levels and level 0 both decode through it when the map is
        // stored as 8-bit sRGB; stored as 16-bit linear (by default on llvmpipe, which `match`
        // models), they read the exact decode rounded to 16 bits.
        let texels = [200u8, 100, 50, 255].repeat(4);
        let tex = Arc::new(Texture::new("srgb", 2, 2, texels, ColorSpace::Srgb).unwrap());
        let mut scene = Scene::new("s", Camera::looking_at(Vec3::Z * 3.0, Vec3::ZERO));
        let mut m = Material::named("m");
        m.set_map(MapKind::Diffuse, Some(TextureMap::new(tex.clone())));
        scene.materials.push(m);
        let sixteen = |b: u8| f64::from(crate::scene::storage::linear16(b)) / 65535.0;
        let decodes: [(super::SrgbStorage, &dyn Fn(u8) -> f64); 3] = [
            (super::SrgbStorage::Srgb8, &fit),
            (super::SrgbStorage::Linear16, &sixteen),
            (super::SrgbStorage::Auto, &sixteen),
        ];
        for (storage, decode) in decodes {
            scene.srgb_storage = storage;
            let mips = super::Mips::of(&scene);
            let map = TextureMap::new(tex.clone());
            let want = glam::DVec3::new(decode(200), decode(100), decode(50)).as_vec3().as_dvec3();
            assert_eq!(mips.level0(&map, glam::DVec2::splat(0.5)).truncate(), want, "{storage:?}");
            let at1 = mips.sample(&map, glam::DVec2::splat(0.5), [glam::DVec2::new(1.0, 0.0), glam::DVec2::ZERO]);
            assert_eq!(at1.truncate(), want, "{storage:?}");
        }
    }
}
