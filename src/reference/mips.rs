//! Mip selection for the `match` reference: the same mip chains the GPU samples, chosen by
//! the Vulkan level-of-detail formula from a pixel's footprint, read trilinearly.
//!
//! The chains come from [`crate::scene::mipmap::chain`], the very bytes uploaded to the GPU
//! image, decoded the way the sampler decodes them (sRGB to linear before filtering). The
//! scale factor is ρ = max(‖∂uv/∂x · size‖, ‖∂uv/∂y · size‖) (the Vulkan specification's
//! isotropic ρ), λ = log₂ ρ clamped to the chain, and with `mipmapMode` LINEAR the result is
//! the bilinear sample of level ⌊λ⌋ blended with level ⌊λ⌋ + 1 by the fraction of λ;
//! λ ≤ 0 magnifies: bilinear at level 0.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DVec2, DVec4};

use super::{sample_map, wrap_coord};
use crate::scene::{ColorSpace, Scene, Texture, TextureMap, mipmap};

/// One level after level 0, decoded to linear RGBA.
struct Level {
    width: u32,
    height: u32,
    texels: Vec<[f32; 4]>,
}

/// The mip chains of every mipmapped 2D map of a scene, by texture.
pub struct Mips {
    chains: HashMap<usize, Vec<Level>>,
}

impl Mips {
    /// Builds (or reads from the disk cache, as the renderer does) the chain of every texture
    /// a mipmapped map of `scene` samples.
    pub fn of(scene: &Scene) -> Mips {
        let mut chains = HashMap::new();
        for m in &scene.materials {
            for kind in crate::scene::MapKind::ALL {
                let Some(map) = m.map(kind) else { continue };
                let tex = &map.texture;
                if !map.filter.uses_mips() || tex.is_cube() {
                    continue;
                }
                chains.entry(key(tex)).or_insert_with(|| decode_chain(tex));
            }
        }
        Mips { chains }
    }

    /// `map` at `uv` (transformed) with the footprint `d = (∂uv/∂x, ∂uv/∂y)`: trilinearly,
    /// or at the nearest level for the `…MipmapNearest` filters (the Vulkan spec's
    /// `d' = ⌈λ + ½⌉ − 1`), texels nearest or bilinear as the filter says.
    pub fn sample(&self, map: &TextureMap, uv: DVec2, d: [DVec2; 2]) -> DVec4 {
        let tex = &map.texture;
        let Some(levels) = self.chains.get(&key(tex)) else { return sample_map(map, uv) };
        let size = DVec2::new(tex.width as f64, tex.height as f64);
        let rho = (d[0] * size).length().max((d[1] * size).length());
        let lambda = rho.log2();
        if lambda.is_nan() || lambda <= 0.0 || levels.is_empty() {
            return sample_map(map, uv);
        }
        let lambda = lambda.min(levels.len() as f64);
        let at =
            |level: usize| if level == 0 { sample_map(map, uv) } else { level_sample(&levels[level - 1], map, uv) };
        if !map.filter.linear_mips() {
            return at(((lambda + 0.5).ceil() - 1.0).clamp(0.0, levels.len() as f64) as usize);
        }
        let lo = lambda.floor() as usize;
        let frac = lambda - lo as f64;
        if frac == 0.0 || lo == levels.len() { at(lo) } else { at(lo).lerp(at(lo + 1), frac) }
    }
}

fn key(tex: &Arc<Texture>) -> usize {
    Arc::as_ptr(tex) as usize
}

fn decode_chain(tex: &Texture) -> Vec<Level> {
    mipmap::chain(tex)
        .into_iter()
        .enumerate()
        .map(|(i, bytes)| {
            let (width, height) = ((tex.width >> (i + 1)).max(1), (tex.height >> (i + 1)).max(1));
            let n = (width * height) as usize;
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
                ColorSpace::Srgb => (0..n)
                    .map(|t| {
                        std::array::from_fn(|c| {
                            let v = bytes[4 * t + c] as f64 / 255.0;
                            (if c == 3 { v } else { crate::metrics::srgb_to_linear(v) }) as f32
                        })
                    })
                    .collect(),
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
}
