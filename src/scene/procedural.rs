//! Procedural surfaces: height fields, the colour maps that go with them, and normal maps
//! derived from heights.
//!
//! # Height fields and normal maps
//!
//! A *height field* gives, per texel, how far the surface stands out (0 = lowest, 1 =
//! highest). Lighting does not care about height itself but about its *slope*: a surface
//! rising to the right faces a little to the left. Writing the height as `h(x, y)`, the
//! unnormalised normal of that surface is `(−∂h/∂x, −∂h/∂y, 1)` in tangent space (x to
//! image-right, y to image-up, z out of the surface). [`normal_map_from_height`] estimates
//! the slopes with *central differences*, `(h[x+1] − h[x−1]) / 2` per texel, scales them by
//! a `strength` (how many texels one unit of height spans — the bump's steepness) and stores
//! the unit normal in a tangent-space normal map. That map is what the renderer samples; the
//! geometry stays flat, yet the lighting shows every bevel.
//!
//! # Conventions
//!
//! * Rows grow *downwards* (row 0 is v = 0, the image top), but tangent-space +y is
//!   image-*up*, so `∂h/∂y_up = −(∂h/∂row)`.
//! * Encoding: `texel = round((n · 0.5 + 0.5) · 255)`, decoded as `n = 2 · texel / 255 − 1`
//!   ([`encode_normal`], [`decode_normal`]); a flat texel is `(128, 128, 255)`.
//! * Everything tiles: differences wrap around the image edges, and every pattern is
//!   periodic over the image, so a map repeated across a wall shows no seams.
//!
//! # Determinism
//!
//! "Noise" here is an integer hash of lattice coordinates, not a random-number generator:
//! the same call gives the same bytes on every machine, so reference images stay valid.

use glam::Vec3;

use super::{ColorSpace, Texture};
use crate::Error;

/// Brick courses per tile (tile = the whole image).
const BRICK_ROWS: f32 = 4.0;
/// Bricks per course; alternate courses are shifted by half a brick.
const BRICKS_PER_ROW: f32 = 2.0;
/// Half-width of a mortar groove, in tile units (≈ 6 texels at 512).
const MORTAR: f32 = 0.012;
/// Width of the rounded brick edge between groove and brick face, in tile units.
const BEVEL: f32 = 0.03;

/// Dimple columns across a dimple tile; rows follow from the image's aspect ratio.
const DIMPLE_COLUMNS: u32 = 24;
/// Dimple radius, in cell units (a cell is 1 × 1).
const DIMPLE_RADIUS: f32 = 0.34;
/// How far a dimple's bottom sits below the surrounding surface (height units).
const DIMPLE_DEPTH: f32 = 0.65;

/// A tileable running-bond brick height field, `width × height` values in [0, 1], row-major
/// with row 0 at the image top.
///
/// Each tile (the whole image) holds 4 courses of 2 bricks. Brick faces sit near
/// 1 (each brick a little higher or lower than its neighbours, with a faint grain), mortar
/// grooves near 0, joined by a smooth bevel so the derived normals have no hard steps.
pub fn brick_height(width: u32, height: u32) -> Vec<f32> {
    map_texels(width, height, |s, t| {
        let brick = brick_at(s, t);
        let bevel = smoothstep(MORTAR, MORTAR + BEVEL, brick.edge);
        let face = 0.9 + 0.06 * hash01(brick.id, 0, 11) + 0.04 * value_noise(s, t, 16, 7);
        let mortar = 0.03 * value_noise(s, t, 64, 3);
        (mortar + (face - mortar) * bevel).clamp(0.0, 1.0)
    })
}

/// The colour map matching [`brick_height`]: reddish bricks of varied tone, light gray
/// mortar in the grooves. sRGB, since it is authored colour.
pub fn brick_diffuse(width: u32, height: u32) -> crate::Result<Texture> {
    let texels = map_texels(width, height, |s, t| {
        let brick = brick_at(s, t);
        let face = brick_colour(brick.id) * (0.88 + 0.12 * value_noise(s, t, 32, 5));
        let mortar = Vec3::new(0.74, 0.73, 0.70) * (0.93 + 0.07 * value_noise(s, t, 64, 9));
        // A narrow blend (≈ 2 texels at 512) instead of a hard edge, against aliasing.
        let k = smoothstep(MORTAR - 0.001, MORTAR + 0.003, brick.edge);
        colour_texel(mortar.lerp(face, k))
    });
    Texture::new("brick diffuse", width, height, texels.concat(), ColorSpace::Srgb)
}

/// A tileable field of round dimples in staggered rows (like a hammered or golf-ball
/// surface): flat surface at 1, dimple bottoms at 0.35.
///
/// Rows are chosen so cells are square *in texels*: a 2:1 image (which a UV sphere's 2:1 uv
/// layout wants) gives round dimples at the sphere's equator.
pub fn dimple_height(width: u32, height: u32) -> Vec<f32> {
    let rows = dimple_rows(width, height);
    map_texels(width, height, |s, t| {
        let d = dimple_at(s, t, rows);
        1.0 - DIMPLE_DEPTH * (1.0 - smoothstep(0.0, DIMPLE_RADIUS, d.radius))
    })
}

/// The colour map matching [`dimple_height`]: a teal enamel with slightly varied, darker
/// dimple interiors. sRGB.
pub fn dimple_diffuse(width: u32, height: u32) -> crate::Result<Texture> {
    let rows = dimple_rows(width, height);
    let texels = map_texels(width, height, |s, t| {
        let d = dimple_at(s, t, rows);
        let tint = 0.9 + 0.1 * hash01(d.id, 1, 21);
        let surface = Vec3::new(0.16, 0.48, 0.55) * (0.94 + 0.06 * value_noise(s, t, 48, 4));
        let inside = Vec3::new(0.09, 0.32, 0.42) * tint;
        let k = smoothstep(DIMPLE_RADIUS * 0.6, DIMPLE_RADIUS, d.radius);
        colour_texel(inside.lerp(surface, k))
    });
    Texture::new("dimple diffuse", width, height, texels.concat(), ColorSpace::Srgb)
}

/// A grayscale view of a height field (`h` in [0, 1], clamped), linear — for inspection
/// and for renderers that want the height itself (parallax).
pub fn height_texture(name: &str, h: &[f32], width: u32, height: u32) -> crate::Result<Texture> {
    check_height_field(name, h, width, height)?;
    let rgba = h.iter().flat_map(|&v| {
        let g = unorm8(v);
        [g, g, g, 255]
    });
    Texture::new(name, width, height, rgba.collect(), ColorSpace::Linear)
}

/// The tangent-space normal map of height field `h` (see the module docs), linear.
///
/// `strength` multiplies the per-texel slopes: with heights in [0, 1], a bevel rising over
/// 15 texels has slope ≈ 0.07, and `strength = 5` tilts it by ≈ 19°. Differences wrap
/// around, so a tileable height gives a tileable normal map.
pub fn normal_map_from_height(name: &str, h: &[f32], width: u32, height: u32, strength: f32) -> crate::Result<Texture> {
    check_height_field(name, h, width, height)?;
    if !strength.is_finite() {
        let msg = format!("`{name}`: normal strength {strength} is not finite");
        return Err(Error::invalid("normal map", msg));
    }
    let (w, rows) = (width as i64, height as i64);
    let at = |x: i64, y: i64| h[(y.rem_euclid(rows) * w + x.rem_euclid(w)) as usize];
    let mut rgba = Vec::with_capacity(h.len() * 4);
    for y in 0..rows {
        for x in 0..w {
            let dh_dx = (at(x + 1, y) - at(x - 1, y)) * 0.5;
            let dh_dy_up = -(at(x, y + 1) - at(x, y - 1)) * 0.5;
            let n = Vec3::new(-strength * dh_dx, -strength * dh_dy_up, 1.0).normalize();
            rgba.extend(encode_normal(n));
        }
    }
    Texture::new(name, width, height, rgba, ColorSpace::Linear)
}

/// Encodes a unit tangent-space normal as an RGBA8 texel: `round((n · 0.5 + 0.5) · 255)`,
/// alpha 255.
pub fn encode_normal(n: Vec3) -> [u8; 4] {
    let e = (n * 0.5 + 0.5) * 255.0;
    let byte = |v: f32| v.round().clamp(0.0, 255.0) as u8;
    [byte(e.x), byte(e.y), byte(e.z), 255]
}

/// Decodes a normal-map texel as the renderer does: `n = 2 · texel / 255 − 1` (not
/// renormalised; quantisation leaves it within ≈ 0.4 % of unit length).
pub fn decode_normal(texel: [u8; 4]) -> Vec3 {
    Vec3::new(texel[0] as f32, texel[1] as f32, texel[2] as f32) * (2.0 / 255.0) - 1.0
}

/// Which brick a tile point falls in, and how far it is from that brick's nearest edge.
struct BrickSample {
    /// Brick identity, stable across the tile's wrap-around (for per-brick variation).
    id: u32,
    /// Distance to the nearest brick edge, in tile units.
    edge: f32,
}

/// The running-bond layout shared by [`brick_height`] and [`brick_diffuse`], so colour and
/// relief line up; `s`, `t` in [0, 1) across the tile.
fn brick_at(s: f32, t: f32) -> BrickSample {
    let y = t * BRICK_ROWS;
    let row = y.floor();
    let fy = y - row;
    let shift = if row as u32 % 2 == 1 { 0.5 } else { 0.0 };
    let x = s * BRICKS_PER_ROW + shift;
    let col = x.floor();
    let fx = x - col;
    // A brick cut by the tile's right edge continues at the left edge: same id.
    let col = col as u32 % BRICKS_PER_ROW as u32;
    let edge = (fx.min(1.0 - fx) / BRICKS_PER_ROW).min(fy.min(1.0 - fy) / BRICK_ROWS);
    let row = row as u32 % BRICK_ROWS as u32;
    BrickSample { id: row * BRICKS_PER_ROW as u32 + col, edge }
}

/// A brick's base colour (sRGB-encoded, 0..1): fired-clay reds from orange-ish to brown.
fn brick_colour(id: u32) -> Vec3 {
    let shade = 0.8 + 0.25 * hash01(id, 0, 31);
    let warm = hash01(id, 0, 37);
    Vec3::new(0.58 + 0.08 * warm, 0.22 + 0.08 * warm, 0.16 + 0.04 * hash01(id, 0, 41)) * shade
}

/// Which dimple cell a point falls in, and its distance from the cell centre.
struct DimpleSample {
    /// Cell identity, for per-dimple variation.
    id: u32,
    /// Distance from the cell's centre, in cell units.
    radius: f32,
}

/// Staggered square-cell layout shared by the dimple maps; `rows` must be even to tile.
fn dimple_at(s: f32, t: f32, rows: u32) -> DimpleSample {
    let y = t * rows as f32;
    let row = y.floor();
    let shift = if row as u32 % 2 == 1 { 0.5 } else { 0.0 };
    let x = s * DIMPLE_COLUMNS as f32 + shift;
    let col = x.floor();
    let radius = (x - col - 0.5).hypot(y - row - 0.5);
    let id = row as u32 % rows * DIMPLE_COLUMNS + col as u32 % DIMPLE_COLUMNS;
    DimpleSample { id, radius }
}

/// An even number of dimple rows giving roughly square cells in texels. Even, because the
/// half-cell stagger alternates per row and must line up across the vertical wrap.
fn dimple_rows(width: u32, height: u32) -> u32 {
    let aspect = height as f32 / width.max(1) as f32;
    let half = (DIMPLE_COLUMNS as f32 * aspect * 0.5).round() as u32;
    2 * half.max(1)
}

/// Evaluates `f(s, t)` at every texel centre, `s = (x + ½) / width`, `t = (y + ½) / height`,
/// row-major from the top row. Sampling centres (not corners) keeps the pattern symmetric
/// under the wrap-around.
fn map_texels<T>(width: u32, height: u32, f: impl Fn(f32, f32) -> T) -> Vec<T> {
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        let t = (y as f32 + 0.5) / height as f32;
        for x in 0..width {
            out.push(f((x as f32 + 0.5) / width as f32, t));
        }
    }
    out
}

/// The size and finiteness checks every height-field consumer needs.
fn check_height_field(name: &str, h: &[f32], width: u32, height: u32) -> crate::Result<()> {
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

fn unorm8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn colour_texel(c: Vec3) -> [u8; 4] {
    [unorm8(c.x), unorm8(c.y), unorm8(c.z), 255]
}

/// Hermite step from 0 at `e0` to 1 at `e1`, with zero slope at both ends — so bevels built
/// from it have continuous normals.
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A well-mixing 32-bit integer hash of a lattice point and a seed (a "lowbias32"-style
/// finaliser): cheap, deterministic, no visible lattice structure.
fn hash(x: u32, y: u32, seed: u32) -> u32 {
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// [`hash`] mapped to [0, 1).
fn hash01(x: u32, y: u32, seed: u32) -> f32 {
    (hash(x, y, seed) >> 8) as f32 / (1u32 << 24) as f32
}

/// Smooth value noise in [0, 1] over a `period × period` lattice spanning the tile; lattice
/// coordinates wrap, so the noise tiles.
fn value_noise(s: f32, t: f32, period: u32, seed: u32) -> f32 {
    let (x, y) = (s * period as f32, t * period as f32);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (smoothstep(0.0, 1.0, x - x0), smoothstep(0.0, 1.0, y - y0));
    let (ix, iy) = (x0 as i64, y0 as i64);
    let p = period as i64;
    let corner = |dx: i64, dy: i64| hash01((ix + dx).rem_euclid(p) as u32, (iy + dy).rem_euclid(p) as u32, seed);
    let top = corner(0, 0) + (corner(1, 0) - corner(0, 0)) * fx;
    let bottom = corner(0, 1) + (corner(1, 1) - corner(0, 1)) * fx;
    top + (bottom - top) * fy
}

#[cfg(test)]
mod tests {
    use super::*;

    fn normals(tex: &Texture) -> impl Iterator<Item = (i64, i64, Vec3)> + '_ {
        let (w, h) = (tex.width as i64, tex.height as i64);
        (0..h).flat_map(move |y| (0..w).map(move |x| (x, y, decode_normal(tex.texel(x, y)))))
    }

    #[test]
    fn heights_are_in_unit_range_and_use_it() {
        let bricks = brick_height(128, 128);
        let dimples = dimple_height(128, 64);
        assert_eq!((bricks.len(), dimples.len()), (128 * 128, 128 * 64));
        for h in [&bricks, &dimples] {
            assert!(h.iter().all(|v| (0.0..=1.0).contains(v)));
            assert!(h.iter().any(|&v| v > 0.9), "raised surface near 1");
        }
        assert!(bricks.iter().any(|&v| v < 0.05), "mortar grooves reach ~0");
        assert!(dimples.iter().any(|&v| v < 0.4), "dimple bottoms are deep");
    }

    #[test]
    fn ramp_to_the_right_tilts_normal_left() {
        let (w, h) = (16, 8);
        let ramp: Vec<f32> = (0..w * h).map(|i| (i % w) as f32 / w as f32).collect();
        let tex = normal_map_from_height("ramp", &ramp, w, h, 4.0).unwrap();
        for (x, _, n) in normals(&tex).filter(|&(x, _, _)| x > 0 && x < w as i64 - 1) {
            assert!(n.x < -0.1, "column {x}: n = {n}");
            assert_eq!(tex.texel(x, 0)[1], 128, "column {x}: n = {n}, expected n.y = 0");
        }
    }

    #[test]
    fn ramp_toward_image_up_tilts_normal_down() {
        let (w, h) = (8, 16);
        let ramp: Vec<f32> = (0..w * h).map(|i| (h - 1 - i / w) as f32 / h as f32).collect();
        let tex = normal_map_from_height("ramp", &ramp, w, h, 4.0).unwrap();
        for (_, y, n) in normals(&tex).filter(|&(_, y, _)| y > 0 && y < h as i64 - 1) {
            assert!(n.y < -0.1, "row {y}: n = {n}");
            assert_eq!(tex.texel(0, y)[0], 128, "row {y}: n = {n}, expected n.x = 0");
        }
    }

    #[test]
    fn constant_height_is_the_flat_texel() {
        let tex = normal_map_from_height("flat", &[0.3; 12], 4, 3, 10.0).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Linear);
        assert!(tex.rgba8.chunks(4).all(|t| t == [128, 128, 255, 255]));
        assert_eq!(encode_normal(Vec3::Z), [128, 128, 255, 255]);
    }

    #[test]
    fn normal_map_wraps_around() {
        let (w, h) = (64u32, 32u32);
        let field = dimple_height(w, h);
        let tex = normal_map_from_height("d", &field, w, h, 5.0).unwrap();
        // Rolling the height by (dx, dy) must roll the normal map exactly: the edges use
        // the opposite side's texels, as every interior texel uses its neighbours.
        let (dx, dy) = (5i64, 3i64);
        let rolled: Vec<f32> = (0..h as i64)
            .flat_map(|y| (0..w as i64).map(move |x| (x, y)))
            .map(|(x, y)| {
                let (sx, sy) = ((x - dx).rem_euclid(w as i64), (y - dy).rem_euclid(h as i64));
                field[(sy * w as i64 + sx) as usize]
            })
            .collect();
        let tex_rolled = normal_map_from_height("r", &rolled, w, h, 5.0).unwrap();
        for (x, y, _) in normals(&tex) {
            assert_eq!(tex.texel(x, y), tex_rolled.texel(x + dx, y + dy), "texel ({x}, {y})");
        }
    }

    /// Across the wrap, neighbouring texels differ no more than neighbours inside do.
    fn assert_tiles(data: &[f32], w: usize, h: usize) {
        let at = |x: usize, y: usize| data[(y % h) * w + x % w];
        let across = |x: usize, y: usize| (at(x, y) - at(x + 1, y)).abs();
        let down = |x: usize, y: usize| (at(x, y) - at(x, y + 1)).abs();
        let max = |it: &mut dyn Iterator<Item = f32>| it.fold(0.0f32, f32::max);
        let all = |y| (0..w).map(move |x| (x, y));
        let inner_x = max(&mut (0..h).flat_map(|y| (0..w - 1).map(move |x| across(x, y))));
        let inner_y = max(&mut (0..h - 1).flat_map(all).map(|(x, y)| down(x, y)));
        let wrap_x = max(&mut (0..h).map(|y| across(w - 1, y)));
        let wrap_y = max(&mut (0..w).map(|x| down(x, h - 1)));
        assert!(wrap_x <= inner_x + 1e-6, "across the wrap {wrap_x} > inside {inner_x}");
        assert!(wrap_y <= inner_y + 1e-6, "down the wrap {wrap_y} > inside {inner_y}");
    }

    #[test]
    fn layouts_and_noise_are_periodic_over_the_tile() {
        let points = (0..23).flat_map(|i| (0..19).map(move |j| (i as f32 / 23.3, j as f32 / 19.7)));
        for (s, t) in points {
            for (s2, t2) in [(s + 1.0, t), (s, t + 1.0)] {
                let (a, b) = (brick_at(s, t), brick_at(s2, t2));
                assert_eq!(a.id, b.id, "brick at ({s}, {t})");
                assert!((a.edge - b.edge).abs() < 1e-5);
                let (a, b) = (dimple_at(s, t, 12), dimple_at(s2, t2, 12));
                assert_eq!(a.id, b.id, "dimple at ({s}, {t})");
                assert!((a.radius - b.radius).abs() < 1e-4);
                assert!((value_noise(s, t, 16, 1) - value_noise(s2, t2, 16, 1)).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn patterns_tile() {
        assert_tiles(&brick_height(96, 96), 96, 96);
        assert_tiles(&dimple_height(96, 48), 96, 48);
        let field = brick_height(96, 96);
        let tex = normal_map_from_height("b", &field, 96, 96, 5.0).unwrap();
        let nx: Vec<f32> = tex.rgba8.chunks(4).map(|t| t[0] as f32).collect();
        assert_tiles(&nx, 96, 96);
    }

    #[test]
    fn diffuse_lines_up_with_height() {
        let (w, h) = (64, 64);
        let field = brick_height(w, h);
        let tex = brick_diffuse(w, h).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Srgb);
        for (i, &v) in field.iter().enumerate() {
            let [r, g, b, _] = tex.texel(i as i64 % w as i64, i as i64 / w as i64);
            if v > 0.85 {
                assert!(r > g + 40 && r > b + 40, "brick texel {i} is not red: {r} {g} {b}");
            } else if v < 0.05 {
                assert!(r > 150 && r.abs_diff(b) < 20, "mortar texel {i} is not gray: {r} {g} {b}");
            }
        }
        assert!(dimple_diffuse(64, 32).is_ok());
    }

    #[test]
    fn grayscale_and_size_checks() {
        let tex = height_texture("h", &[0.0, 0.5, 1.0, 2.0], 2, 2).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Linear);
        assert_eq!(tex.texel(1, 0), [128, 128, 128, 255]);
        assert_eq!(tex.texel(1, 1), [255, 255, 255, 255], "clamped");
        assert!(height_texture("h", &[0.0; 3], 2, 2).is_err());
        assert!(normal_map_from_height("h", &[], 0, 0, 1.0).is_err());
        assert!(normal_map_from_height("h", &[f32::NAN; 4], 2, 2, 1.0).is_err());
        assert!(normal_map_from_height("h", &[0.0; 4], 2, 2, f32::INFINITY).is_err());
    }
}
