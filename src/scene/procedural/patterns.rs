//! Test patterns for the teaching scenes, each made to show one thing plainly: bands of
//! constant gloss (and their printed exponents), a labelled uv grid that gives away
//! flips, seams and stretch, an asymmetric image for comparing wrap modes, and two cut-outs
//! for alpha testing (a leaf in a colour map's alpha, a chain-link fence opacity map).

use std::f32::consts::PI;

use glam::Vec3;

use super::common::{hsv, map_texels, smoothstep, supersample, to_bytes, unorm8, value_noise};
use super::text::{TextBlock, glyph};
use crate::Error;
use crate::scene::{ColorSpace, Texture};

/// Horizontal bands of constant gloss (UNORM), top to bottom, one per entry of
/// `exponents_log2`: band `i` has `g = k_i / 11`, so its Phong exponent `α = 2^(11·g)` is
/// `2^k_i` (up to the 8-bit rounding of g). Each `k` must be in [0, 11].
pub fn gloss_bands(width: u32, height: u32, exponents_log2: &[f32]) -> crate::Result<Texture> {
    check_bands("gloss bands", exponents_log2)?;
    let n = exponents_log2.len();
    let texels = map_texels(width, height, |_, t| {
        let g = unorm8(exponents_log2[band_of(t, n)] / 11.0);
        [g, g, g, 255]
    });
    Texture::new("gloss bands", width, height, texels.concat(), ColorSpace::Linear)
}

/// The colour map that goes with [`gloss_bands`] (sRGB): a uniform `base` colour
/// (sRGB-encoded, 0..1) with thin light lines between the bands and, in each band, its
/// exponent `2^k` written at u = 0.125, 0.375, 0.625 and 0.875 — so a viewer can read which
/// exponent gives which highlight.
pub fn gloss_band_labels(width: u32, height: u32, exponents_log2: &[f32], base: Vec3) -> crate::Result<Texture> {
    check_bands("gloss band labels", exponents_log2)?;
    let n = exponents_log2.len();
    let labels: Vec<String> = exponents_log2.iter().map(|k| format!("{}", 2f32.powf(*k).round() as u32)).collect();
    let lines: Vec<[&str; 1]> = labels.iter().map(|l| [l.as_str()]).collect();
    let (w, h) = (width as f32, height as f32);
    let band_h = h / n as f32;
    let blocks: Vec<Vec<TextBlock<'_>>> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let (y0, y1) = (band_h * (i as f32 + 0.25), band_h * (i as f32 + 0.75));
            (0..4)
                .map(|c| TextBlock::fit(l, [w * (c as f32 * 0.25 + 0.05), y0, w * (c as f32 * 0.25 + 0.2), y1]))
                .collect()
        })
        .collect();
    let line_half = (h / 256.0).max(0.5);
    let texels = supersample(width, height, 3, |x, y| {
        let band = band_of(y / h, n);
        let to_line = (y - band_h * (y / band_h).round()).abs();
        let mut c = base;
        if to_line < line_half && y > line_half && y < h - line_half {
            c = Vec3::splat(0.75);
        }
        if blocks[band].iter().any(|b| b.ink(x, y)) {
            c = Vec3::splat(0.9);
        }
        c.extend(1.0)
    });
    Texture::new("gloss band labels", width, height, to_bytes(&texels), ColorSpace::Srgb)
}

fn check_bands(name: &str, exponents_log2: &[f32]) -> crate::Result<()> {
    if exponents_log2.is_empty() || exponents_log2.iter().any(|k| !(0.0..=11.0).contains(k)) {
        let msg = format!("`{name}`: need at least one band, each log2 exponent in [0, 11]");
        return Err(Error::invalid("texture", msg));
    }
    Ok(())
}

/// The band (of `n`) that image fraction `t` falls in.
fn band_of(t: f32, n: usize) -> usize {
    ((t * n as f32).max(0.0) as usize).min(n - 1)
}

/// A UV test grid (sRGB): `size × size` texels, 8 × 8 cells. Each cell carries a label —
/// a column letter A–H (left to right, growing with u) and a row digit 1–8 (top to bottom,
/// growing with v) — and a dark notch in its top-left corner; columns differ in hue, cells
/// alternate light and dark, and dark lines separate them. Mirrored or upside-down labels
/// give away a flipped mapping; a jump in labels shows a seam; stretched letters show
/// distortion.
pub fn uv_grid(size: u32) -> crate::Result<Texture> {
    const CELLS: u32 = 8;
    let cell = size as f32 / CELLS as f32;
    let labels: Vec<String> = (0..CELLS * CELLS)
        .map(|i| format!("{}{}", char::from(b'A' + (i % CELLS) as u8), char::from(b'1' + (i / CELLS) as u8)))
        .collect();
    let lines: Vec<[&str; 1]> = labels.iter().map(|l| [l.as_str()]).collect();
    let blocks: Vec<TextBlock<'_>> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let (x0, y0) = ((i as u32 % CELLS) as f32 * cell, (i as u32 / CELLS) as f32 * cell);
            TextBlock::fit(l, [x0 + 0.2 * cell, y0 + 0.25 * cell, x0 + 0.8 * cell, y0 + 0.75 * cell])
        })
        .collect();
    let line = (cell / 40.0).max(0.75);
    let texels = supersample(size, size, 3, |x, y| {
        let (cx, cy) = (x / cell, y / cell);
        let (col, row) = ((cx as u32).min(CELLS - 1), (cy as u32).min(CELLS - 1));
        let (fx, fy) = (cx - col as f32, cy - row as f32);
        let light = (col + row) % 2 == 0;
        let mut c = hsv(col as f32 / CELLS as f32, if light { 0.3 } else { 0.55 }, if light { 0.95 } else { 0.75 });
        let border = fx.min(1.0 - fx).min(fy.min(1.0 - fy)) * cell;
        if border < line || fx + fy < 0.16 || blocks[(row * CELLS + col) as usize].ink(x, y) {
            c = Vec3::splat(0.08);
        }
        c.extend(1.0)
    });
    Texture::new("uv grid", size, size, to_bytes(&texels), ColorSpace::Srgb)
}

/// A small asymmetric image for comparing wrap modes (sRGB, meant for `Filter::Nearest`):
/// a dark "F" on cream, framed by a one-texel border that is red along the top, blue along
/// the bottom, green down the left and yellow down the right (top and bottom own the
/// corners). No flip, mirror or rotation maps it onto itself, so every wrap mode's copy,
/// mirror, smear or border is unmistakable. `size` ≥ 9 texels (16 gives texels big enough
/// to count).
pub fn wrap_test(size: u32) -> crate::Result<Texture> {
    if size < 9 {
        return Err(Error::invalid("texture", format!("wrap test image: size {size} < 9")));
    }
    let scale = ((size - 2) / 7).max(1);
    let (x0, y0) = ((size - 5 * scale) / 2, (size - 7 * scale) / 2);
    let f = glyph(b'F');
    let mut rgba = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let c = if y == 0 {
                [220, 40, 40]
            } else if y == size - 1 {
                [40, 70, 220]
            } else if x == 0 {
                [40, 180, 60]
            } else if x == size - 1 {
                [235, 200, 30]
            } else {
                let (gx, gy) = (x.wrapping_sub(x0) / scale, y.wrapping_sub(y0) / scale);
                let ink = x >= x0 && y >= y0 && gx < 5 && gy < 7 && (f[gy as usize] >> (4 - gx)) & 1 == 1;
                if ink { [30, 30, 40] } else { [240, 230, 200] }
            };
            rgba.extend([c[0], c[1], c[2], 255]);
        }
    }
    Texture::new("wrap test", size, size, rgba, ColorSpace::Srgb)
}

/// A single leaf as a cut-out (sRGB): green with a lighter midrib and side veins and a
/// slightly curved, hence asymmetric, outline; **alpha** is the leaf's coverage (1 inside,
/// 0 outside, anti-aliased), for `AlphaMode::Mask` through the diffuse map's alpha. The
/// colour continues outside the outline so filtering never drags in a dark fringe.
pub fn leaf_diffuse(size: u32) -> crate::Result<Texture> {
    let n = size as f32;
    let texels = supersample(size, size, 4, |x, y| {
        let (s, t) = (x / n - 0.5, y / n - 0.5);
        // q: 0 at the tip (top) to 1 at the base; the midrib bows to the right.
        let q = (t + 0.44) / 0.76;
        let bow = 0.05 * (PI * q.clamp(0.0, 1.0)).sin();
        let xr = s - bow;
        let half_width = 0.27 * (PI * q.clamp(0.0, 1.0).powf(0.75)).sin();
        let blade = (0.0..=1.0).contains(&q) && xr.abs() < half_width;
        let stem = (0.32..0.48).contains(&t) && (s - 0.0).abs() < 0.012 + 0.01 * (0.48 - t);
        let vein = ((q * 9.0 - xr.abs() * 7.0).rem_euclid(1.0) - 0.5).abs() < 0.06 && xr.abs() < half_width * 0.85;
        let mut c = Vec3::new(0.26, 0.48, 0.13) * (0.85 + 0.3 * value_noise(x / n, y / n, 16, 81));
        if xr.abs() < 0.008 + 0.006 * q || vein {
            c = Vec3::new(0.55, 0.68, 0.30);
        }
        if stem && !blade {
            c = Vec3::new(0.45, 0.35, 0.15);
        }
        c.extend(f32::from(blade || stem))
    });
    Texture::new("leaf", size, size, to_bytes(&texels), ColorSpace::Srgb)
}

/// A chain-link fence opacity map (UNORM, red = green = blue = opacity): one diamond of wire
/// per image, anti-aliased, tileable — the wires are 1, the holes 0.
pub fn fence_alpha(size: u32) -> crate::Result<Texture> {
    const WIRE: f32 = 0.035;
    let aa = 0.75 / size.max(1) as f32;
    let texels = map_texels(size, size, |s, t| {
        let along = |d: f32| (d.rem_euclid(1.0) - 0.5).abs().mul_add(-1.0, 0.5) / std::f32::consts::SQRT_2;
        let d = along(s + t).min(along(s - t));
        let a = unorm8(1.0 - smoothstep(WIRE - aa, WIRE + aa, d));
        [a, a, a, 255]
    });
    Texture::new("fence alpha", size, size, texels.concat(), ColorSpace::Linear)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::procedural::testing::{assert_tiles, channel};

    #[test]
    fn gloss_bands_encode_the_exponents() {
        let ks = [1.0, 4.0, 8.0, 11.0];
        let tex = gloss_bands(8, 40, &ks).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Linear);
        for (band, k) in ks.iter().enumerate() {
            let g = tex.texel(3, band as i64 * 10 + 5)[0] as f32 / 255.0;
            let alpha = (11.0 * g).exp2();
            assert!((alpha.log2() - k).abs() < 0.03, "band {band}: alpha {alpha} for 2^{k}");
        }
        let g: Vec<u8> = (0..40).map(|y| tex.texel(0, y)[0]).collect();
        assert!(g.windows(2).all(|p| p[0] <= p[1]), "bands increase downwards");
        assert!(gloss_bands(8, 8, &[]).is_err() && gloss_bands(8, 8, &[12.0]).is_err());
        let labels = gloss_band_labels(128, 64, &ks, Vec3::new(0.3, 0.1, 0.1)).unwrap();
        assert_eq!(labels.color_space, ColorSpace::Srgb);
        assert!(channel(&labels, 1).iter().any(|&v| v > 200), "labels are printed");
    }

    #[test]
    fn uv_grid_cells_differ_and_are_labelled() {
        let grid = uv_grid(256).unwrap();
        assert_eq!((grid.width, grid.height, grid.color_space), (256, 256, ColorSpace::Srgb));
        // Cell backgrounds (sampled off the label) differ in hue along u.
        let bg = |col: i64, row: i64| grid.texel(col * 32 + 26, row * 32 + 4);
        assert_ne!(bg(0, 0), bg(1, 0));
        assert_ne!(bg(0, 0), bg(2, 0));
        // Every cell has ink (its label) and its top-left notch is dark.
        for row in 0..8 {
            for col in 0..8 {
                let dark = (8..24)
                    .flat_map(|y| (8..24).map(move |x| (x, y)))
                    .filter(|&(x, y)| grid.texel(col * 32 + x, row * 32 + y)[0] < 60)
                    .count();
                assert!(dark > 20, "cell ({col}, {row}) has no label");
                assert!(grid.texel(col * 32 + 1, row * 32 + 1)[0] < 60, "cell ({col}, {row}) notch");
            }
        }
        // The labels make the image asymmetric under a left-right flip.
        let flipped = |x: i64, y: i64| grid.texel(255 - x, y);
        assert!((0..256).any(|y| (0..256).any(|x| grid.texel(x, y) != flipped(x, y))));
    }

    #[test]
    fn wrap_test_is_asymmetric() {
        let tex = wrap_test(16).unwrap();
        assert_eq!((tex.width, tex.height, tex.color_space), (16, 16, ColorSpace::Srgb));
        let n = 16i64;
        let differs = |f: &dyn Fn(i64, i64) -> (i64, i64)| {
            (0..n).any(|y| {
                (0..n).any(|x| {
                    let (a, b) = f(x, y);
                    tex.texel(x, y) != tex.texel(a, b)
                })
            })
        };
        assert!(differs(&|x, y| (n - 1 - x, y)), "left-right mirror");
        assert!(differs(&|x, y| (x, n - 1 - y)), "top-bottom mirror");
        assert!(differs(&|x, y| (n - 1 - x, n - 1 - y)), "half turn");
        assert!(differs(&|x, y| (y, x)), "transpose");
        // Each border has its own colour, so clamping and mirroring are visible per side.
        let sides = [tex.texel(8, 0), tex.texel(8, n - 1), tex.texel(0, 8), tex.texel(n - 1, 8)];
        for i in 0..4 {
            for j in i + 1..4 {
                assert_ne!(sides[i], sides[j], "borders {i} and {j}");
            }
        }
        assert!(wrap_test(4).is_err());
        assert!(wrap_test(32).is_ok());
    }

    #[test]
    fn cut_out_maps_have_holes_and_solid_parts() {
        let fence = fence_alpha(64).unwrap();
        assert_eq!(fence.color_space, ColorSpace::Linear);
        let a = channel(&fence, 0);
        assert!(a.contains(&0) && a.contains(&255));
        let holes = a.iter().filter(|&&v| v == 0).count();
        assert!(holes > a.len() / 2, "a fence is mostly holes: {holes} of {}", a.len());
        let af: Vec<f32> = a.iter().map(|&v| v as f32).collect();
        assert_tiles(&af, 64, 64);

        let leaf = leaf_diffuse(64).unwrap();
        assert_eq!(leaf.color_space, ColorSpace::Srgb);
        assert_eq!(leaf.texel(0, 0)[3], 0, "corner is cut away");
        assert_eq!(leaf.texel(32, 28)[3], 255, "the blade is solid");
        assert!(leaf.texel(0, 0)[1] > 60, "colour continues outside the outline (no dark fringe)");
        let alpha = channel(&leaf, 3);
        assert!(alpha.iter().any(|&v| v > 0 && v < 255), "anti-aliased outline");
    }
}
