//! Mip chains, built on the CPU.
//!
//! # What a mip chain is for
//!
//! A texture seen from far away covers fewer pixels than it has texels; sampling it at one
//! point per pixel then skips texels and aliases (shimmering bricks, moiré on a grid). A mip
//! chain stores the image again at half, quarter, … the size, each level averaging the one
//! above, so the sampler can read a level whose texels are about pixel-sized (the level of
//! detail, from the uv derivatives) and blend two levels (trilinear filtering).
//!
//! # How the levels are made here
//!
//! Level `i` is level `i − 1` resampled to `max(1, ⌊w/2⌋) × max(1, ⌊h/2⌋)` exactly as
//! `vkCmdBlitImage` with a linear filter defines it: each destination texel centre maps to
//! `(x + ½) · w_src / w_dst` in the source, which is filtered bilinearly (edges clamped). For
//! even sizes that is the average of a 2×2 block. Colour textures are filtered in linear light
//! (decode sRGB, average, encode — the blit between `_SRGB` images does the same), so a chain
//! of a black-and-white checker converges to middle grey in *light*, not in code values.
//!
//! # Normal maps: the spread of the normals
//!
//! Averaging a normal map's texels averages its normals, and where they differ the mean `m`
//! is shorter than 1: a far-away bumpy surface is a spread of directions, which widens its
//! highlight (Toksvig 2005). Specular anti-aliasing reads that spread. Taken from the length
//! of the filtered 8-bit texel itself it would be swamped by quantisation (an 8-bit unit
//! normal decodes to a length 1 ± 0.7 %, which at a Blinn-Phong exponent of 64 lowers it by
//! a fifth on a flat map), so a texture with [`MipRule::NormalSpread`] carries it in its
//! alpha instead, computed here in floating point: level `i`'s `m` is level `i − 1`'s resampled the
//! same way, starting from the *unit* level-0 normals (decoded in the map's encoding, so it
//! holds for two-channel and octahedral maps too, whose averaged texels do not decode to
//! the averaged normal), and alpha is `1 − σ` with Toksvig's `σ² = (1 − |m|)/|m|`, clamped
//! to [0, 1]. σ rather than σ² keeps the small spreads that matter at high exponents
//! distinct at 8 bits (σ = 1/255 is σ² = 1.5·10⁻⁵).
//!
//! Why on the CPU: a GPU blit chain costs a CPU driver (lavapipe) far more than this loop,
//! and a chain built once can be kept in the disk cache (see [`crate::default_cache_dir`]),
//! keyed by the texels it was made from.

use glam::DVec3;

use super::{ColorSpace, MipRule, Texture};
use crate::cache::ContentHash;

/// The number of levels of a full chain for a `w`×`h` image.
pub fn level_count(w: u32, h: u32) -> u32 {
    32 - w.max(h).max(1).leading_zeros()
}

/// Every level of `tex` after level 0, in order, each with every layer (a cube's six faces
/// consecutive), as the bytes the GPU image holds (RGBA8, or RGBA32F for float textures).
pub fn chain(tex: &Texture) -> Vec<Vec<u8>> {
    let cache = crate::cache::default_cache_dir().map(|d| d.join("mips").join(format!("{:016x}.mips", key(tex))));
    if let Some(levels) = cache.as_deref().and_then(|p| read(p, tex)) {
        return levels;
    }
    let levels = build(tex);
    if let Some(p) = &cache {
        write(p, &levels);
    }
    levels
}

/// The chain without the cache.
fn build(tex: &Texture) -> Vec<Vec<u8>> {
    let layers = tex.layers as usize;
    let mut size = [tex.width, tex.height];
    // Level 0 as linear floats, one Vec per layer.
    let texel_count = (tex.width * tex.height) as usize;
    let mut current: Vec<Vec<[f32; 4]>> = (0..layers)
        .map(|l| {
            let range = l * texel_count..(l + 1) * texel_count;
            match tex.color_space {
                ColorSpace::Float => tex.rgba32f[range.start * 4..range.end * 4]
                    .chunks_exact(4)
                    .map(|c| [c[0], c[1], c[2], c[3]])
                    .collect(),
                cs => tex.rgba8[range.start * 4..range.end * 4].chunks_exact(4).map(|c| decode(c, cs)).collect(),
            }
        })
        .collect();
    // The mean unit normal of each texel's footprint (normal maps prepared for specular
    // anti-aliasing), resampled level by level like the texels.
    let mut normals: Option<Vec<Vec<[f32; 4]>>> = match tex.mips {
        MipRule::Average => None,
        MipRule::NormalSpread(encoding) => Some(
            current
                .iter()
                .map(|layer| {
                    let unit = |t: &[f32; 4]| {
                        let c = DVec3::new(t[0] as f64, t[1] as f64, t[2] as f64);
                        super::normal_encoding::decode(encoding, c).try_normalize().unwrap_or(DVec3::ZERO)
                    };
                    layer.iter().map(|t| unit(t).as_vec3().extend(0.0).to_array()).collect()
                })
                .collect(),
        ),
    };
    let mut out = Vec::new();
    for _ in 1..level_count(tex.width, tex.height) {
        let next = [(size[0] / 2).max(1), (size[1] / 2).max(1)];
        current = current.iter().map(|layer| downsample(layer, size, next)).collect();
        if let Some(normals) = normals.as_mut() {
            *normals = normals.iter().map(|layer| downsample(layer, size, next)).collect();
            for (texels, means) in current.iter_mut().zip(normals.iter()) {
                for (t, m) in texels.iter_mut().zip(means) {
                    t[3] = 1.0 - spread(glam::Vec3::from_slice(&m[..3]).as_dvec3().length()) as f32;
                }
            }
        }
        size = next;
        // A 16-bit UNORM texture's levels are what its 16-bit image holds, so the references
        // read what the GPU does (each level made from the unrounded one above, as 8-bit
        // levels are).
        let stored = |v: f32| if tex.unorm16 { super::round_unorm16(v.clamp(0.0, 1.0)) } else { v };
        let bytes = match tex.color_space {
            ColorSpace::Float => current.iter().flatten().flatten().flat_map(|&f| stored(f).to_le_bytes()).collect(),
            cs => current.iter().flatten().flat_map(|t| encode(t, cs)).collect(),
        };
        out.push(bytes);
    }
    out
}

/// Toksvig's spread σ of normals whose mean has length `m`: `σ² = (1 − m)/m`, clamped to
/// [0, 1] (σ = 1 already makes any exponent above a few nearly flat; `m = 0`, normals that
/// cancel, is the largest spread).
pub fn spread(m: f64) -> f64 {
    if m <= 0.0 { 1.0 } else { ((1.0 - m) / m).max(0.0).sqrt().min(1.0) }
}

/// A texel as linear floats (alpha is never sRGB-encoded).
fn decode(c: &[u8], cs: ColorSpace) -> [f32; 4] {
    let f = |v: u8| v as f32 / 255.0;
    match cs {
        ColorSpace::Srgb => {
            let l = |v: u8| crate::metrics::srgb_to_linear(v as f64 / 255.0) as f32;
            [l(c[0]), l(c[1]), l(c[2]), f(c[3])]
        }
        _ => [f(c[0]), f(c[1]), f(c[2]), f(c[3])],
    }
}

fn encode(t: &[f32; 4], cs: ColorSpace) -> [u8; 4] {
    let unorm = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    match cs {
        ColorSpace::Srgb => {
            let s = |v: f32| crate::metrics::encode_srgb8(v as f64);
            [s(t[0]), s(t[1]), s(t[2]), unorm(t[3])]
        }
        _ => t.map(unorm),
    }
}

/// `src` (`from` texels) resampled to `to` as a linear blit does (module docs).
fn downsample(src: &[[f32; 4]], from: [u32; 2], to: [u32; 2]) -> Vec<[f32; 4]> {
    let [sw, sh] = from.map(|v| v as usize);
    let at = |x: usize, y: usize| src[y.min(sh - 1) * sw + x.min(sw - 1)];
    let mut out = Vec::with_capacity((to[0] * to[1]) as usize);
    for y in 0..to[1] {
        let sy = (y as f32 + 0.5) * sh as f32 / to[1] as f32 - 0.5;
        let (y0, fy) = (sy.floor().max(0.0) as usize, (sy - sy.floor().max(0.0)).clamp(0.0, 1.0));
        for x in 0..to[0] {
            let sx = (x as f32 + 0.5) * sw as f32 / to[0] as f32 - 0.5;
            let (x0, fx) = (sx.floor().max(0.0) as usize, (sx - sx.floor().max(0.0)).clamp(0.0, 1.0));
            let (a, b, c, d) = (at(x0, y0), at(x0 + 1, y0), at(x0, y0 + 1), at(x0 + 1, y0 + 1));
            out.push(std::array::from_fn(|i| {
                let top = a[i] + (b[i] - a[i]) * fx;
                let bottom = c[i] + (d[i] - c[i]) * fx;
                top + (bottom - top) * fy
            }));
        }
    }
    out
}

/// The cache key: the texels, their layout and colour space, and the code that filters them.
fn key(tex: &Texture) -> u64 {
    let mut h = ContentHash::derived("mips");
    h.add(&[tex.width, tex.height, tex.layers, tex.color_space as u32].map(u32::to_le_bytes).concat());
    h.add(format!("{:?} {}", tex.mips, tex.unorm16).as_bytes());
    h.add(&tex.rgba8).add(bytemuck::cast_slice(&tex.rgba32f));
    h.finish()
}

const MAGIC: &[u8; 8] = b"LAMMIPS1";

fn write(path: &std::path::Path, levels: &[Vec<u8>]) {
    let mut bytes = MAGIC.to_vec();
    bytes.extend((levels.len() as u64).to_le_bytes());
    for l in levels {
        bytes.extend((l.len() as u64).to_le_bytes());
    }
    for l in levels {
        bytes.extend_from_slice(l);
    }
    crate::cache::write_atomic(path, &bytes);
}

/// The cached chain of `tex`, if the file holds exactly the levels `tex` needs.
fn read(path: &std::path::Path, tex: &Texture) -> Option<Vec<Vec<u8>>> {
    let bytes = std::fs::read(path).ok()?;
    let rest = bytes.strip_prefix(MAGIC.as_slice())?;
    let word = |i: usize| Some(u64::from_le_bytes(rest.get(8 * i..8 * i + 8)?.try_into().ok()?) as usize);
    let n = word(0)?;
    if n + 1 != level_count(tex.width, tex.height) as usize {
        return None;
    }
    let texel = if tex.color_space == ColorSpace::Float { 16 } else { 4 };
    let mut size = [tex.width as usize, tex.height as usize];
    let mut offset = 8 * (n + 1);
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        size = [(size[0] / 2).max(1), (size[1] / 2).max(1)];
        let len = word(i + 1)?;
        if len != size[0] * size[1] * texel * tex.layers as usize {
            return None;
        }
        out.push(rest.get(offset..offset + len)?.to_vec());
        offset += len;
    }
    (offset == rest.len()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_levels_average_2x2_blocks_in_linear_light() {
        // A 2×2 checker of sRGB black and white: one level below, the average *light* is ½,
        // which sRGB encodes as 188, not 128.
        let t = Texture::new(
            "c",
            2,
            2,
            [0, 0, 0, 255, 255, 255, 255, 255, 255, 255, 255, 255, 0, 0, 0, 255].to_vec(),
            ColorSpace::Srgb,
        )
        .unwrap();
        let levels = build(&t);
        assert_eq!(levels, vec![vec![188, 188, 188, 255]]);
        let linear = Texture::new("c", 2, 2, t.rgba8.clone(), ColorSpace::Linear).unwrap();
        assert_eq!(build(&linear), vec![vec![128, 128, 128, 255]]);
    }

    #[test]
    fn normal_spread_is_toksvigs_sigma_of_the_unit_normals() {
        // Normals tilted ±θ about y in a 2×2 map: their mean has length cos θ, so one level
        // below alpha is 1 − σ with σ² = (1 − cos θ)/cos θ; a flat map keeps alpha 1.
        let theta: f64 = 0.3;
        let byte = |v: f64| ((v * 0.5 + 0.5) * 255.0).round() as u8;
        let tilt = |s: f64| [byte(s * theta.sin()), byte(0.0), byte(theta.cos()), 0];
        let texels = [tilt(1.0), tilt(-1.0), tilt(-1.0), tilt(1.0)].concat();
        let t = Texture::new("n", 2, 2, texels, ColorSpace::Linear).unwrap();
        let prepared = t.clone().with_normal_spread(super::super::NormalEncoding::Xyz);
        assert!(prepared.rgba8.chunks_exact(4).all(|t| t[3] == 255), "level 0 has no spread");
        let levels = build(&prepared);
        let sigma = ((1.0 - theta.cos()) / theta.cos()).sqrt();
        let alpha = levels[0][3] as f64 / 255.0;
        assert!((alpha - (1.0 - sigma)).abs() <= 1.0 / 255.0, "alpha {alpha}, 1 − σ = {}", 1.0 - sigma);
        // RGB still averages the texels, as for any linear texture.
        assert_eq!(levels[0][..3], build(&t)[0][..3]);
        let flat = Texture::new("f", 4, 4, [128, 128, 255, 7].repeat(16), ColorSpace::Linear).unwrap();
        let levels = build(&flat.with_normal_spread(super::super::NormalEncoding::Xyz));
        assert!(levels.iter().flatten().skip(3).step_by(4).all(|a| *a == 255), "a flat map never spreads");
        assert_eq!(spread(0.0), 1.0);
        assert_eq!(spread(1.0), 0.0);
    }

    #[test]
    fn odd_and_thin_sizes_follow_the_blit_rule() {
        // Texels 0, 40, 80, 120, 160 in a row.
        let t = Texture::new("thin", 5, 1, (0..20).map(|i| (i / 4 * 40) as u8).collect(), ColorSpace::Linear).unwrap();
        let levels = build(&t);
        assert_eq!(levels.len() as u32 + 1, level_count(5, 1));
        // 5 → 2: destination centres land at 1.25 and 3.75 source texels, so the bilinear
        // taps are at 0.75 (between texels 0 and 1) and 3.25 (between 3 and 4).
        assert_eq!(levels[0], [30, 30, 30, 30, 130, 130, 130, 130]);
        // 2 → 1: the centre lands exactly between the two.
        assert_eq!(levels[1], [80, 80, 80, 80]);
    }

    #[test]
    fn cube_faces_are_filtered_apart() {
        let big = |v: u8| Texture::new("f", 4, 4, vec![v; 64], ColorSpace::Linear).unwrap();
        let cube = Texture::cube("c", [big(0), big(50), big(100), big(150), big(200), big(250)]).unwrap();
        let levels = build(&cube);
        assert_eq!(levels.len(), 2);
        let l1 = &levels[0];
        assert_eq!(l1.len(), 6 * 2 * 2 * 4);
        for (f, v) in [0u8, 50, 100, 150, 200, 250].iter().enumerate() {
            assert!(l1[f * 16..f * 16 + 16].chunks(4).all(|t| t[0] == *v), "face {f} bled");
        }
    }

    #[test]
    fn a_cached_chain_reads_back_and_a_wrong_file_is_a_miss() {
        let t = Texture::new("g", 8, 4, (0..128).map(|i| (i * 2) as u8).collect(), ColorSpace::Srgb).unwrap();
        let levels = build(&t);
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/tmp-mip-cache/t.mips");
        write(&path, &levels);
        assert_eq!(read(&path, &t), Some(levels));
        let bigger = Texture::new("g", 16, 4, vec![0; 256], ColorSpace::Srgb).unwrap();
        assert!(read(&path, &bigger).is_none(), "a chain of another size");
        assert_ne!(
            key(&t),
            key(&Texture::new("g", 4, 8, t.rgba8.clone(), ColorSpace::Srgb).unwrap()),
            "the key sees the shape"
        );
        std::fs::write(&path, b"LAMMIPS1").unwrap();
        assert!(read(&path, &t).is_none());
    }
}
