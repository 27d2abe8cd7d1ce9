//! The small helpers every generator shares: evaluating a function at texel centres or
//! supersampled over each texel, the deterministic integer hash and the tileable value
//! noise built on it, a smooth step, a wrap-around blur, and the encodings from floats to
//! texel bytes (UNORM, sRGB) with HSV for picking hues.

use glam::{Vec3, Vec4};

use crate::Error;

/// Evaluates `f(s, t)` at every texel centre, `s = (x + ½) / width`, `t = (y + ½) / height`,
/// row-major from the top row. Sampling centres (not corners) keeps the pattern symmetric
/// under the wrap-around.
///
/// Rows are evaluated in parallel (every texel is a pure function of its position, so the
/// result does not depend on the thread count).
pub(super) fn map_texels<T: Send>(width: u32, height: u32, f: impl Fn(f32, f32) -> T + Sync) -> Vec<T> {
    use rayon::prelude::*;
    let rows: Vec<Vec<T>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let t = (y as f32 + 0.5) / height as f32;
            (0..width).map(|x| f((x as f32 + 0.5) / width as f32, t)).collect()
        })
        .collect();
    rows.into_iter().flatten().collect()
}

/// The size and finiteness checks every height-field consumer needs.
pub(super) fn check_height_field(name: &str, h: &[f32], width: u32, height: u32) -> crate::Result<()> {
    let expected = width as usize * height as usize;
    if expected == 0 || h.len() != expected {
        let msg = format!("`{name}` is {width}x{height} but holds {} heights", h.len());
        return Err(Error::invalid("height field", msg));
    }
    if let Some(i) = h.iter().position(|v| !v.is_finite()) {
        let msg = format!("`{name}` has a non-finite height at texel {i}");
        return Err(Error::invalid("height field", msg));
    }
    Ok(())
}

pub(super) fn unorm8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

pub(super) fn colour_texel(c: Vec3) -> [u8; 4] {
    [unorm8(c.x), unorm8(c.y), unorm8(c.z), 255]
}

/// Hermite step from 0 at `e0` to 1 at `e1`, with zero slope at both ends — so bevels built
/// from it have continuous normals.
pub(super) fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A well-mixing 32-bit integer hash of a lattice point and a seed (a "lowbias32"-style
/// finaliser): cheap, deterministic, no visible lattice structure.
pub(super) fn hash(x: u32, y: u32, seed: u32) -> u32 {
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// [`hash`] mapped to [0, 1).
pub(super) fn hash01(x: u32, y: u32, seed: u32) -> f32 {
    (hash(x, y, seed) >> 8) as f32 / (1u32 << 24) as f32
}

/// Smooth value noise in [0, 1] over a `period × period` lattice spanning the tile; lattice
/// coordinates wrap, so the noise tiles.
pub(super) fn value_noise(s: f32, t: f32, period: u32, seed: u32) -> f32 {
    let (x, y) = (s * period as f32, t * period as f32);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (smoothstep(0.0, 1.0, x - x0), smoothstep(0.0, 1.0, y - y0));
    // The lattice cells on each axis, wrapped into 0..period: a remainder only off the tile
    // (callers pass s, t in [0, 1], so the common case is the one compare).
    let p = period.max(1) as i64;
    let wrap = |i: i64| if (0..p).contains(&i) { i as u32 } else { i.rem_euclid(p) as u32 };
    let cells = |c: f32| {
        let i = c as i64;
        let i1 = if i + 1 == p { 0 } else { wrap(i + 1) };
        (wrap(i), i1)
    };
    let ((x0, x1), (y0, y1)) = (cells(x0), cells(y0));
    let (c00, c10) = (hash01(x0, y0, seed), hash01(x1, y0, seed));
    let (c01, c11) = (hash01(x0, y1, seed), hash01(x1, y1, seed));
    let top = c00 + (c10 - c00) * fx;
    let bottom = c01 + (c11 - c01) * fx;
    top + (bottom - top) * fy
}

/// Averages `f(x, y)` over `n × n` stratified points of every texel, in texel coordinates
/// (texel `(i, j)` spans `[i, i + 1) × [j, j + 1)`), row-major from the top: anti-aliasing
/// for hard-edged patterns.
pub(super) fn supersample(width: u32, height: u32, n: u32, f: impl Fn(f32, f32) -> Vec4 + Sync) -> Vec<Vec4> {
    use rayon::prelude::*;
    let n = n.max(1);
    let step = 1.0 / n as f32;
    let texel = |x: u32, y: u32| {
        let mut sum = Vec4::ZERO;
        for j in 0..n {
            for i in 0..n {
                sum += f(x as f32 + (i as f32 + 0.5) * step, y as f32 + (j as f32 + 0.5) * step);
            }
        }
        sum * (step * step)
    };
    let rows: Vec<Vec<Vec4>> = (0..height).into_par_iter().map(|y| (0..width).map(|x| texel(x, y)).collect()).collect();
    rows.into_iter().flatten().collect()
}

/// Already-encoded RGBA values in [0, 1] as bytes.
pub(super) fn to_bytes(texels: &[Vec4]) -> Vec<u8> {
    texels.iter().flat_map(|c| c.to_array().map(unorm8)).collect()
}

/// A wrap-around blur (three box passes of `radius` texels each way, close to a Gaussian).
pub(super) fn blur_wrap(field: &[f32], width: u32, height: u32, radius: u32) -> Vec<f32> {
    let (w, h, r) = (width as i64, height as i64, radius as i64);
    let norm = 1.0 / (2 * r + 1) as f32;
    let mut a = field.to_vec();
    let mut b = vec![0.0; a.len()];
    use rayon::prelude::*;
    for _ in 0..3 {
        b.par_chunks_mut(w as usize).enumerate().for_each(|(y, row)| {
            for (x, out) in row.iter_mut().enumerate() {
                let sum: f32 = (-r..=r).map(|k| a[y * w as usize + (x as i64 + k).rem_euclid(w) as usize]).sum();
                *out = sum * norm;
            }
        });
        a.par_chunks_mut(w as usize).enumerate().for_each(|(y, row)| {
            for (x, out) in row.iter_mut().enumerate() {
                let sum: f32 = (-r..=r).map(|k| b[((y as i64 + k).rem_euclid(h) * w) as usize + x]).sum();
                *out = sum * norm;
            }
        });
    }
    a
}

/// Encodes a linear value as an sRGB byte.
pub(super) fn srgb8(linear: f32) -> u8 {
    let x = linear.clamp(0.0, 1.0);
    unorm8(if x <= 0.003_130_8 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 })
}

/// A linear RGB colour as an opaque sRGB texel.
pub(super) fn srgb_texel(c: Vec3) -> [u8; 4] {
    [srgb8(c.x), srgb8(c.y), srgb8(c.z), 255]
}

/// HSV (each in [0, 1], hue wrapping) to RGB.
pub(super) fn hsv(h: f32, s: f32, v: f32) -> Vec3 {
    let h6 = h.rem_euclid(1.0) * 6.0;
    let f = |n: f32| {
        let k = (n + h6) % 6.0;
        v - v * s * k.min(4.0 - k).clamp(0.0, 1.0)
    };
    Vec3::new(f(5.0), f(3.0), f(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_noise_tiles_and_wraps_its_lattice_anywhere() {
        // Against the definition: bilinear (smoothstep-weighted) interpolation of the hashes
        // of the four lattice corners, each corner index taken modulo the period.
        let reference = |s: f32, t: f32, period: u32, seed: u32| {
            let (x, y) = (s * period as f32, t * period as f32);
            let (x0, y0) = (x.floor(), y.floor());
            let (fx, fy) = (smoothstep(0.0, 1.0, x - x0), smoothstep(0.0, 1.0, y - y0));
            let p = period as i64;
            let c = |dx: i64, dy: i64| {
                hash01((x0 as i64 + dx).rem_euclid(p) as u32, (y0 as i64 + dy).rem_euclid(p) as u32, seed)
            };
            let top = c(0, 0) + (c(1, 0) - c(0, 0)) * fx;
            top + (c(0, 1) + (c(1, 1) - c(0, 1)) * fx - top) * fy
        };
        for period in [1, 3, 16, 48] {
            for i in -40..=80 {
                let (s, t) = (i as f32 * 0.0173, 1.0 - i as f32 * 0.0219);
                assert_eq!(value_noise(s, t, period, 9), reference(s, t, period, 9), "({s}, {t}) period {period}");
            }
            // Tileable: one tile apart is the same value (up to the rounding of s * period).
            let (a, b) = (value_noise(0.3, 0.7, period, 2), value_noise(1.3, -0.3, period, 2));
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    #[test]
    fn srgb_encoding_and_hsv_helpers() {
        assert_eq!((srgb8(0.0), srgb8(1.0), srgb8(2.0), srgb8(-1.0)), (0, 255, 255, 0));
        assert_eq!(srgb8(0.2159), 128);
        assert!(hsv(0.0, 1.0, 1.0).abs_diff_eq(Vec3::X, 1e-6));
        assert!(hsv(1.0 / 3.0, 1.0, 1.0).abs_diff_eq(Vec3::Y, 1e-6));
        assert!(hsv(0.5, 0.0, 0.5).abs_diff_eq(Vec3::splat(0.5), 1e-6));
    }
}
