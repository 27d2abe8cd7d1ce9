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
//!
//! # What else is here
//!
//! The built-in teaching scenes ([`super::builtin`]) need one small generator per technique:
//!
//! * **Colour maps** (sRGB): [`planet_diffuse`], [`tile_diffuse`], [`uv_grid`] (a checker
//!   with a letter–digit label per cell, so orientation and seams are visible),
//!   [`wrap_test`] (an asymmetric "F" with a different colour on each border),
//!   [`leaf_diffuse`] (its alpha is the leaf's outline), [`text_label`].
//! * **Specular colour and gloss**: [`tile_specular`] (shiny tiles, dull grout),
//!   [`brick_specular`], [`gloss_bands`] / [`gloss_band_labels`], [`dimple_gloss`]. Gloss is
//!   data (UNORM, `α = 2^(11·g)`), specular colour is colour (sRGB).
//! * **Emission** (sRGB): [`emission_text`] — glowing lettering on black.
//! * **Opacity** (UNORM): [`fence_alpha`].
//! * **Heights**: [`tile_height`], [`emboss_height`]; [`sphere_object_normal_map`] turns a
//!   height into an *object-space* normal map for [`super::shapes::uv_sphere`] that decodes
//!   to the same normals as the tangent-space map of the same height.
//! * **Light maps**: [`bake_light_map`], a small analytic bake (one point light with soft
//!   sphere shadows, ambient with soft corner and contact occlusion) into a texel atlas,
//!   stored as float ([`light_map_float`]) or sRGB ([`light_map_srgb`]).
//! * **Environment**: [`sky_cube`], a gradient sky with a sun disc over a gridded ground, as
//!   a six-face cube map; [`cube_face_direction`] and [`cube_face_uv`] document and
//!   implement the face orientation convention.
//!
//! Lettering uses a built-in 5 × 7 pixel font (A–Z, 0–9 and a few signs).

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3, Vec4};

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
    let rgba = tangent_normals(h, width, height, strength).into_iter().flat_map(encode_normal).collect();
    Texture::new(name, width, height, rgba, ColorSpace::Linear)
}

/// The unit tangent-space normals of a (checked) height field, row-major: central
/// differences that wrap around the edges, scaled by `strength`.
fn tangent_normals(h: &[f32], width: u32, height: u32, strength: f32) -> Vec<Vec3> {
    let (w, rows) = (width as i64, height as i64);
    let at = |x: i64, y: i64| h[(y.rem_euclid(rows) * w + x.rem_euclid(w)) as usize];
    let mut normals = Vec::with_capacity(h.len());
    for y in 0..rows {
        for x in 0..w {
            let dh_dx = (at(x + 1, y) - at(x - 1, y)) * 0.5;
            let dh_dy_up = -(at(x, y + 1) - at(x, y - 1)) * 0.5;
            normals.push(Vec3::new(-strength * dh_dx, -strength * dh_dy_up, 1.0).normalize());
        }
    }
    normals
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

// ─── Colour maps for the teaching scenes ────────────────────────────────────────────────

/// A sphere-ready "planet" colour map (sRGB): value-noise continents in green and brown,
/// oceans from deep to shallow blue, white polar caps. The noise wraps in u, so the
/// sphere's seam is invisible; use a 2:1 image for [`super::shapes::uv_sphere`].
pub fn planet_diffuse(width: u32, height: u32) -> crate::Result<Texture> {
    let texels = map_texels(width, height, |s, t| {
        let e = 0.5 * value_noise(s, t, 6, 51) + 0.3 * value_noise(s, t, 12, 52) + 0.2 * value_noise(s, t, 24, 53);
        let c = if e < 0.5 {
            Vec3::new(0.04, 0.14, 0.36).lerp(Vec3::new(0.10, 0.36, 0.55), smoothstep(0.3, 0.5, e))
        } else {
            Vec3::new(0.22, 0.45, 0.16).lerp(Vec3::new(0.52, 0.40, 0.24), smoothstep(0.5, 0.72, e))
        };
        let latitude = (t - 0.5).abs() * 2.0;
        let ice = smoothstep(0.78, 0.86, latitude + 0.08 * value_noise(s, t, 24, 54));
        colour_texel(c.lerp(Vec3::splat(0.93), ice))
    });
    Texture::new("planet diffuse", width, height, texels.concat(), ColorSpace::Srgb)
}

/// Tiles per side of a tile image.
const TILES: f32 = 4.0;
/// Half-width of a grout line, in image units (≈ 7 texels at 512).
const GROUT: f32 = 0.014;
/// Width of a tile's rounded edge, in image units.
const TILE_BEVEL: f32 = 0.02;

/// Which tile a point falls in, whether it is a gold one, and how far it is from the
/// tile's nearest edge (image units).
struct TileSample {
    id: u32,
    gold: bool,
    edge: f32,
}

/// The 4 × 4 tile layout shared by the tile maps (`s`, `t` in [0, 1) across the image);
/// gold and blue tiles alternate like a checkerboard.
fn tile_at(s: f32, t: f32) -> TileSample {
    let (x, y) = (s * TILES, t * TILES);
    let (col, row) = (x.floor(), y.floor());
    let (fx, fy) = (x - col, y - row);
    let edge = fx.min(1.0 - fx).min(fy.min(1.0 - fy)) / TILES;
    let (c, r) = (col as u32 % TILES as u32, row as u32 % TILES as u32);
    TileSample { id: r * TILES as u32 + c, gold: (c + r) % 2 == 1, edge }
}

/// Glazed wall tiles (sRGB): a checkerboard of deep-blue and gold-brown glazes, each tile a
/// little lighter or darker, in light gray grout. Pairs with [`tile_specular`] and
/// [`tile_height`]; tileable.
pub fn tile_diffuse(width: u32, height: u32) -> crate::Result<Texture> {
    let texels = map_texels(width, height, |s, t| {
        let tile = tile_at(s, t);
        let glaze = if tile.gold { Vec3::new(0.50, 0.36, 0.14) } else { Vec3::new(0.10, 0.22, 0.50) };
        let face = glaze * (0.9 + 0.2 * hash01(tile.id, 0, 61));
        let grout = Vec3::new(0.55, 0.53, 0.49) * (0.9 + 0.1 * value_noise(s, t, 64, 62));
        colour_texel(grout.lerp(face, smoothstep(GROUT - 0.001, GROUT + 0.003, tile.edge)))
    });
    Texture::new("tile diffuse", width, height, texels.concat(), ColorSpace::Srgb)
}

/// The specular colour of [`tile_diffuse`]'s tiles (sRGB): the blue glaze reflects white
/// (0.85), the gold glaze reflects gold like a metal, the grout hardly at all (0.03) — so
/// highlights stop dead at every grout line.
pub fn tile_specular(width: u32, height: u32) -> crate::Result<Texture> {
    let texels = map_texels(width, height, |s, t| {
        let tile = tile_at(s, t);
        let face = if tile.gold { Vec3::new(1.0, 0.76, 0.33) } else { Vec3::splat(0.85) };
        colour_texel(Vec3::splat(0.03).lerp(face, smoothstep(GROUT - 0.001, GROUT + 0.003, tile.edge)))
    });
    Texture::new("tile specular", width, height, texels.concat(), ColorSpace::Srgb)
}

/// The height field of [`tile_diffuse`]'s tiles: flat faces at 0.9 with rounded edges,
/// sunken grout near 0. Tileable, values in [0, 1].
pub fn tile_height(width: u32, height: u32) -> Vec<f32> {
    map_texels(width, height, |s, t| {
        let tile = tile_at(s, t);
        let bevel = smoothstep(GROUT, GROUT + TILE_BEVEL, tile.edge);
        let face = 0.9 + 0.05 * hash01(tile.id, 0, 63);
        let grout = 0.04 * value_noise(s, t, 64, 64);
        (grout + (face - grout) * bevel).clamp(0.0, 1.0)
    })
}

/// The specular colour of [`brick_diffuse`]'s bricks (sRGB): fired faces a faint, uneven
/// 0.3, mortar almost none.
pub fn brick_specular(width: u32, height: u32) -> crate::Result<Texture> {
    let texels = map_texels(width, height, |s, t| {
        let brick = brick_at(s, t);
        let face = 0.3 * (0.7 + 0.3 * value_noise(s, t, 32, 71));
        let k = smoothstep(MORTAR - 0.001, MORTAR + 0.003, brick.edge);
        colour_texel(Vec3::splat(0.02 + (face - 0.02) * k))
    });
    Texture::new("brick specular", width, height, texels.concat(), ColorSpace::Srgb)
}

/// A gloss map for [`dimple_height`] (UNORM): the enamel surface at g = 0.6 (α ≈ 97), the
/// dimple interiors rougher at g = 0.35 (α ≈ 14).
pub fn dimple_gloss(width: u32, height: u32) -> crate::Result<Texture> {
    let rows = dimple_rows(width, height);
    let texels = map_texels(width, height, |s, t| {
        let d = dimple_at(s, t, rows);
        let g = unorm8(0.35 + 0.25 * smoothstep(DIMPLE_RADIUS * 0.6, DIMPLE_RADIUS, d.radius));
        [g, g, g, 255]
    });
    Texture::new("dimple gloss", width, height, texels.concat(), ColorSpace::Linear)
}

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

/// Text on a plain background (sRGB), for labels: `lines` centred with a 10 % margin, `ink`
/// on `paper` (both sRGB-encoded, 0..1).
pub fn text_label(
    name: &str,
    width: u32,
    height: u32,
    lines: &[&str],
    ink: Vec3,
    paper: Vec3,
) -> crate::Result<Texture> {
    let (w, h) = (width as f32, height as f32);
    let block = TextBlock::fit(lines, [0.1 * w, 0.1 * h, 0.9 * w, 0.9 * h]);
    let texels = supersample(width, height, 3, |x, y| (if block.ink(x, y) { ink } else { paper }).extend(1.0));
    Texture::new(name, width, height, to_bytes(&texels), ColorSpace::Srgb)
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

/// Glowing lettering for an emission map (sRGB, black elsewhere): `lines` centred in
/// `rect` (`[x0, y0, x1, y1]` as fractions of the image), optionally inside a glowing frame
/// along the rect's edge, in `colour` (sRGB-encoded, 0..1) with a white-hot core and a
/// soft halo.
pub fn emission_text(
    name: &str,
    width: u32,
    height: u32,
    lines: &[&str],
    colour: Vec3,
    rect: [f32; 4],
    frame: bool,
) -> crate::Result<Texture> {
    let (w, h) = (width as f32, height as f32);
    let outer = [rect[0] * w, rect[1] * h, rect[2] * w, rect[3] * h];
    let thick = (w.min(h) / 96.0).max(1.0);
    let inset = |r: [f32; 4], d: f32| [r[0] + d, r[1] + d, r[2] - d, r[3] - d];
    let inner = inset(outer, thick);
    let block = TextBlock::fit(lines, if frame { inset(outer, 5.0 * thick) } else { outer });
    let inside = |r: [f32; 4], x: f32, y: f32| x >= r[0] && x < r[2] && y >= r[1] && y < r[3];
    let ink: Vec<f32> = supersample(width, height, 3, |x, y| {
        let on = block.ink(x, y) || (frame && inside(outer, x, y) && !inside(inner, x, y));
        Vec4::splat(f32::from(on))
    })
    .iter()
    .map(|v| v.x)
    .collect();
    let glow = blur_wrap(&ink, width, height, (w.min(h) / 64.0).max(1.0) as u32);
    let texels: Vec<Vec4> = ink
        .iter()
        .zip(&glow)
        .map(|(&core, &halo)| {
            let c = colour.lerp(Vec3::ONE, 0.45 * core) * (core + 1.2 * halo).min(1.0);
            c.extend(1.0)
        })
        .collect();
    Texture::new(name, width, height, to_bytes(&texels), ColorSpace::Srgb)
}

/// Raised lettering as a height field, for bump maps: `lines` centred inside a raised frame,
/// at 0.85 over a 0.15 base, with soft shoulders (a wrap-around blur, so it tiles). Values
/// in [0, 1], row-major from the top.
pub fn emboss_height(width: u32, height: u32, lines: &[&str]) -> Vec<f32> {
    let (w, h) = (width as f32, height as f32);
    let m = 0.06 * w.min(h);
    let thick = 0.03 * w.min(h);
    let block = TextBlock::fit(lines, [m + 3.0 * thick, m + 3.0 * thick, w - m - 3.0 * thick, h - m - 3.0 * thick]);
    let ink: Vec<f32> = supersample(width, height, 2, |x, y| {
        let edge = (x - m).min(w - m - x).min((y - m).min(h - m - y));
        Vec4::splat(f32::from(block.ink(x, y) || (0.0..thick).contains(&edge)))
    })
    .iter()
    .map(|v| v.x)
    .collect();
    let soft = blur_wrap(&ink, width, height, (w.min(h) / 160.0).max(1.0) as u32);
    soft.iter().map(|v| (0.15 + 0.7 * v).clamp(0.0, 1.0)).collect()
}

/// The **object-space** normal map of height field `h` on a [`super::shapes::uv_sphere`]
/// (UNORM; 2:1 images suit the sphere's uv layout).
///
/// Each texel's tangent-space normal is computed exactly as [`normal_map_from_height`] does,
/// then rotated into the sphere's analytic tangent frame at that texel's uv — T eastward
/// (along increasing u), B northward (image-up), N radially out — and stored as an object
/// direction. That is the frame MikkTSpace produces on the sphere (up to its per-vertex
/// interpolation), so this map lights the sphere like the tangent-space map of the same
/// height, without needing tangents. It is only valid on that sphere layout, unrotated in
/// object space.
pub fn sphere_object_normal_map(
    name: &str,
    h: &[f32],
    width: u32,
    height: u32,
    strength: f32,
) -> crate::Result<Texture> {
    check_height_field(name, h, width, height)?;
    if !strength.is_finite() {
        let msg = format!("`{name}`: normal strength {strength} is not finite");
        return Err(Error::invalid("normal map", msg));
    }
    let normals = tangent_normals(h, width, height, strength);
    let mut rgba = Vec::with_capacity(normals.len() * 4);
    for (i, ts) in normals.iter().enumerate() {
        let (x, y) = (i % width as usize, i / width as usize);
        let [t, b, n] = sphere_frame((x as f32 + 0.5) / width as f32, (y as f32 + 0.5) / height as f32);
        rgba.extend(encode_normal((ts.x * t + ts.y * b + ts.z * n).normalize()));
    }
    Texture::new(name, width, height, rgba, ColorSpace::Linear)
}

/// The analytic tangent frame `[T, B, N]` of [`super::shapes::uv_sphere`] at uv (u, v):
/// longitude φ = 2πu from −Z, polar angle θ = πv from +Y; `B = N × T` points toward
/// decreasing v.
pub fn sphere_frame(u: f32, v: f32) -> [Vec3; 3] {
    let (st, ct) = (PI * v).sin_cos();
    let (sp, cp) = (TAU * u).sin_cos();
    let n = Vec3::new(-st * sp, ct, -st * cp);
    let t = Vec3::new(-cp, 0.0, sp);
    let b = Vec3::new(ct * sp, st, ct * cp);
    [t, b, n]
}

// ─── Light maps ─────────────────────────────────────────────────────────────────────────

/// How strongly a perpendicular plane darkens ambient light right at the corner.
const CORNER_OCCLUSION: f32 = 0.7;
/// Distance (world units) over which a corner's darkening fades (e-folding).
const CORNER_FALLOFF: f32 = 0.45;
/// The most a sphere darkens ambient light (at contact, where it would hide the whole sky).
const SPHERE_OCCLUSION: f32 = 0.85;
/// Padding, in texels, baked around each rectangle chart.
const CHART_PADDING: f32 = 2.0;

/// A surface covered by a light map: which part of the atlas it occupies and where that
/// part lies in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BakeSurface {
    /// A flat rectangle: the atlas rectangle `atlas_min..atlas_max` (uv set 1, v down) maps
    /// linearly onto the world parallelogram `origin + s·u_edge + t·v_edge`, s, t ∈ [0, 1]
    /// (`origin` is the chart's top-left). Its normal is `normalize(v_edge × u_edge)`: u to
    /// the right and v downwards seen from the front. Two texels of padding around the
    /// rectangle are baked too (extending the plane), so filtering at a chart's edge never
    /// fetches unrelated texels.
    Rect {
        /// Top-left of the chart in the atlas.
        atlas_min: Vec2,
        /// Bottom-right of the chart in the atlas.
        atlas_max: Vec2,
        /// World position of the chart's top-left.
        origin: Vec3,
        /// World vector along the chart's top edge.
        u_edge: Vec3,
        /// World vector down the chart's left edge.
        v_edge: Vec3,
    },
    /// The whole atlas onto a sphere laid out like [`super::shapes::uv_sphere`] (u =
    /// longitude from −Z, v = 0 at the +Y pole), so that mesh's uv set 0 can serve as its uv
    /// set 1.
    Sphere {
        /// World centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
}

/// What [`bake_light_map`] bakes: one point light, ambient light, and the occluders that
/// shade them.
#[derive(Clone, Debug, PartialEq)]
pub struct Bake {
    /// World position of the point light.
    pub light_position: Vec3,
    /// Its diffuse radiance `L_d` (linear RGB).
    pub light_color: Vec3,
    /// `(k_c, k_l, k_q)`, as for [`super::Light::Point`].
    pub attenuation: Vec3,
    /// Radius of the light, which sets how soft shadow edges are.
    pub light_radius: f32,
    /// Ambient light `L_a` (linear RGB), darkened by occlusion.
    pub ambient: Vec3,
    /// Spheres `(centre, radius)` that cast soft shadows and darken ambient light near them.
    pub spheres: Vec<(Vec3, f32)>,
    /// Planes `(point, unit normal)` — floor, walls — that darken ambient light in the
    /// corners they form with other surfaces.
    pub planes: Vec<(Vec3, Vec3)>,
}

/// Bakes *incident light* — what arrives at each texel's surface point, before any albedo —
/// into a `width × height` atlas of linear RGB, row-major with row 0 at v = 0:
///
/// ```text
/// E(p, n) = L_a · occlusion(p, n) + L_d · max(n·l, 0) · 1/(k_c + k_l·d + k_q·d²) · shadow(p)
/// ```
///
/// It is a teaching bake, analytic and cheap, not global illumination:
///
/// * `shadow` — for each sphere between the point and the light, how far the ray to the
///   light's centre misses the sphere, against a penumbra that widens with the distance
///   behind the sphere (a light of `light_radius`): soft shadows.
/// * `occlusion` — each plane darkens surfaces facing it by up to 70 % at contact, fading
///   with an e-folding distance of 0.45 units (soft corners where floor meets wall); each
///   sphere by its projected solid-angle fraction `cos · (r/d)²`, at most 85 % (contact
///   shadows).
///
/// Texels outside every surface hold the ambient light, so filtering never bleeds black.
/// A surface's own sphere (a point on or inside it) neither shadows nor occludes it; its
/// `n·l` already does.
pub fn bake_light_map(width: u32, height: u32, surfaces: &[BakeSurface], bake: &Bake) -> crate::Result<Vec<Vec3>> {
    let bad = |m: String| Err(Error::invalid("light map bake", m));
    if width == 0 || height == 0 {
        return bad(format!("atlas is {width}x{height}"));
    }
    let finite = bake.light_position.is_finite()
        && bake.light_color.is_finite()
        && bake.attenuation.is_finite()
        && bake.ambient.is_finite()
        && bake.light_radius.is_finite()
        && bake.spheres.iter().all(|(c, r)| c.is_finite() && r.is_finite())
        && bake.planes.iter().all(|(p, n)| p.is_finite() && n.is_finite());
    if !finite || bake.attenuation.min_element() < 0.0 || bake.attenuation.max_element() <= 0.0 {
        return bad("values must be finite and the attenuation >= 0, not all zero".into());
    }
    let (w, h) = (width as usize, height as usize);
    let mut out = vec![bake.ambient; w * h];
    // 0: nothing yet, 1: another chart's padding, 2: a chart's interior.
    let mut owner = vec![0u8; w * h];
    for (i, surface) in surfaces.iter().enumerate() {
        match *surface {
            BakeSurface::Rect { atlas_min, atlas_max, origin, u_edge, v_edge } => {
                let normal = v_edge.cross(u_edge);
                let inside_atlas = atlas_min.cmpge(Vec2::ZERO).all() && atlas_max.cmple(Vec2::ONE).all();
                if !inside_atlas || atlas_min.cmpge(atlas_max).any() || !normal.is_finite() || normal.length() < 1e-9 {
                    return bad(format!(
                        "surface {i}: the atlas rectangle must lie in [0, 1]² and the edges span a plane"
                    ));
                }
                let normal = normal.normalize();
                let size = Vec2::new(width as f32, height as f32);
                let texels = (atlas_max - atlas_min) * size;
                let lo = ((atlas_min * size) - CHART_PADDING).floor().max(Vec2::ZERO);
                let hi = ((atlas_max * size) + CHART_PADDING).ceil().min(size);
                for y in lo.y as usize..hi.y as usize {
                    for x in lo.x as usize..hi.x as usize {
                        let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                        let st = (centre - atlas_min * size) / texels;
                        let interior = st.cmpge(Vec2::ZERO).all() && st.cmple(Vec2::ONE).all();
                        let k = y * w + x;
                        if interior || owner[k] == 0 {
                            owner[k] = if interior { 2 } else { 1 };
                            out[k] = incident(bake, origin + st.x * u_edge + st.y * v_edge, normal);
                        }
                    }
                }
            }
            BakeSurface::Sphere { center, radius } => {
                if !(center.is_finite() && radius.is_finite() && radius > 0.0) {
                    return bad(format!("surface {i}: the sphere needs a finite centre and a positive radius"));
                }
                for y in 0..h {
                    for x in 0..w {
                        let [_, _, n] = sphere_frame((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                        out[y * w + x] = incident(bake, center + n * radius, n);
                        owner[y * w + x] = 2;
                    }
                }
            }
        }
    }
    Ok(out)
}

/// [`bake_light_map`]'s `E(p, n)`.
fn incident(bake: &Bake, p: Vec3, n: Vec3) -> Vec3 {
    let mut occlusion = 1.0;
    for &(q, m) in &bake.planes {
        let m = m.normalize_or_zero();
        let d = (p - q).dot(m).max(0.0);
        let facing = 0.5 - 0.5 * n.dot(m);
        occlusion *= 1.0 - CORNER_OCCLUSION * facing * (-d / CORNER_FALLOFF).exp();
    }
    let outside = |c: Vec3, r: f32| (p - c).length() > r * 1.001;
    for &(c, r) in bake.spheres.iter().filter(|(c, r)| outside(*c, *r)) {
        let to = c - p;
        let d = to.length();
        occlusion *= 1.0 - SPHERE_OCCLUSION * (n.dot(to) / d).max(0.0) * (r / d).powi(2);
    }
    let ambient = bake.ambient * occlusion;
    let to_light = bake.light_position - p;
    let dist = to_light.length();
    if dist < 1e-6 {
        return ambient;
    }
    let l = to_light / dist;
    let lambert = n.dot(l).max(0.0);
    if lambert == 0.0 {
        return ambient;
    }
    let k = bake.attenuation;
    let attenuation = 1.0 / (k.x + k.y * dist + k.z * dist * dist).max(1e-6);
    let mut shadow = 1.0;
    for &(c, r) in bake.spheres.iter().filter(|(c, r)| outside(*c, *r)) {
        let t = (c - p).dot(l);
        if t <= 0.0 || t >= dist {
            continue;
        }
        let miss = (p + l * t - c).length();
        let penumbra = (bake.light_radius * t / dist).max(1e-3);
        shadow *= smoothstep(r - penumbra, r + penumbra, miss);
    }
    ambient + bake.light_color * (lambert * attenuation * shadow)
}

/// A baked atlas as a float light map ([`ColorSpace::Float`]): values above 1 (near the
/// light) survive.
pub fn light_map_float(name: &str, width: u32, height: u32, texels: &[Vec3]) -> crate::Result<Texture> {
    let rgba = texels.iter().flat_map(|c| [c.x, c.y, c.z, 1.0]).collect();
    Texture::new_float(name, width, height, rgba)
}

/// A baked atlas as an sRGB light map (8 bits, sRGB-encoded like a photo of the light):
/// values are clamped to [0, 1], so anything brighter than 1 is lost.
pub fn light_map_srgb(name: &str, width: u32, height: u32, texels: &[Vec3]) -> crate::Result<Texture> {
    let rgba = texels.iter().flat_map(|&c| srgb_texel(c)).collect();
    Texture::new(name, width, height, rgba, ColorSpace::Srgb)
}

// ─── Environment: a procedural sky cube map ─────────────────────────────────────────────

/// Angular radius of [`sky_cube`]'s sun disc, radians (≈ 2.6°, five times the real sun, so
/// its reflection is easy to find).
pub const SUN_ANGULAR_RADIUS: f32 = 0.045;

/// Unit direction *toward* [`sky_cube`]'s sun: up, to the left and behind a camera on +Z
/// looking down −Z. A directional light matching the sky travels along its negation.
pub fn sky_sun_direction() -> Vec3 {
    Vec3::new(-0.4, 0.5, 0.75).normalize()
}

/// The unit direction through point (u, v) of cube-map face `face` (0..6 in Vulkan's
/// order +X, −X, +Y, −Y, +Z, −Z), u, v in [0, 1] with v = 0 at the face's top row.
///
/// This is the standard cube-map convention (Vulkan spec, "Cube Map Face Selection";
/// identical in OpenGL and D3D). With `sc = 2u − 1`, `tc = 2v − 1`:
///
/// | face | direction | u grows toward | v grows toward |
/// | --- | --- | --- | --- |
/// | +X | `( 1, −tc, −sc)` | −Z | −Y |
/// | −X | `(−1, −tc,  sc)` | +Z | −Y |
/// | +Y | `( sc,  1,  tc)` | +X | +Z |
/// | −Y | `( sc, −1, −tc)` | +X | −Z |
/// | +Z | `( sc, −tc,  1)` | +X | −Y |
/// | −Z | `(−sc, −tc, −1)` | −X | −Y |
///
/// Each side face is thus stored upright (v toward −Y) as seen from the cube's centre in a
/// *left-handed* view — the convention's RenderMan heritage — which is why, seen from
/// inside a right-handed world, the side faces look mirrored as images. Only sampling
/// matters: a renderer that samples `texture(cube, d)` with world direction `d` sees each
/// texel in the direction this function gives it. [`cube_face_uv`] is the inverse.
pub fn cube_face_direction(face: u32, u: f32, v: f32) -> Vec3 {
    let (sc, tc) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    let d = match face {
        0 => Vec3::new(1.0, -tc, -sc),
        1 => Vec3::new(-1.0, -tc, sc),
        2 => Vec3::new(sc, 1.0, tc),
        3 => Vec3::new(sc, -1.0, -tc),
        4 => Vec3::new(sc, -tc, 1.0),
        _ => Vec3::new(-sc, -tc, -1.0),
    };
    d.normalize()
}

/// The face and (u, v) a cube-map lookup in direction `d` reads, by the spec's major-axis
/// rule (ties go to X, then Y); the inverse of [`cube_face_direction`].
pub fn cube_face_uv(d: Vec3) -> (u32, Vec2) {
    let a = d.abs();
    let (face, sc, tc, ma) = if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 { (0, -d.z, -d.y, a.x) } else { (1, d.z, -d.y, a.x) }
    } else if a.y >= a.z {
        if d.y >= 0.0 { (2, d.x, d.z, a.y) } else { (3, d.x, -d.z, a.y) }
    } else if d.z >= 0.0 {
        (4, d.x, -d.y, a.z)
    } else {
        (5, -d.x, -d.y, a.z)
    };
    let ma = ma.max(f32::MIN_POSITIVE);
    (face, Vec2::new(0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0)))
}

/// The linear radiance [`sky_cube`] stores for direction `d`: above the horizon a gradient
/// from a pale horizon to a deep-blue zenith with a warm glow around the sun and the sun's
/// disc; below it a sandy ground plane one unit down, ruled with a light one-unit grid that
/// fades, with the ground, into haze toward the horizon.
pub fn sky_radiance(d: Vec3) -> Vec3 {
    let d = d.normalize_or(Vec3::Y);
    let horizon = Vec3::new(0.62, 0.72, 0.85);
    if d.y >= 0.0 {
        let zenith = Vec3::new(0.06, 0.17, 0.48);
        let sky = horizon.lerp(zenith, d.y.powf(0.6));
        let angle = d.dot(sky_sun_direction()).clamp(-1.0, 1.0).acos();
        let glow = Vec3::new(1.0, 0.8, 0.55) * (0.45 * (-angle / 0.1).exp() + 0.12 * (-angle / 0.6).exp());
        let disc = 1.0 - smoothstep(SUN_ANGULAR_RADIUS * 0.8, SUN_ANGULAR_RADIUS, angle);
        (sky + glow).lerp(Vec3::new(1.0, 0.97, 0.9), disc)
    } else {
        let hit = d * (1.0 / -d.y);
        let distance = Vec2::new(hit.x, hit.z).length();
        let line = |c: f32| (c - c.round()).abs();
        let grid = 1.0 - smoothstep(0.02, 0.045, line(hit.x).min(line(hit.z)));
        let ground = Vec3::new(0.30, 0.25, 0.18).lerp(Vec3::new(0.80, 0.78, 0.72), grid * (-distance / 14.0).exp());
        ground.lerp(horizon * 0.8, 1.0 - (-distance / 30.0).exp())
    }
}

/// A procedural sky as a cube map (sRGB, `size × size` faces, ≤ 256 recommended): the
/// [`sky_radiance`] of each texel's direction ([`cube_face_direction`] gives the face
/// layout), averaged over 2 × 2 samples per texel. Faces in Vulkan's order +X, −X, +Y, −Y,
/// +Z, −Z, each with v = 0 at its top row.
pub fn sky_cube(size: u32) -> crate::Result<Texture> {
    if size == 0 || size > 2048 {
        return Err(Error::invalid("cube map", format!("sky face size {size} must be in 1..=2048")));
    }
    let n = size as f32;
    let face = |f: u32| {
        let texels = supersample(size, size, 2, |x, y| sky_radiance(cube_face_direction(f, x / n, y / n)).extend(1.0));
        let rgba = texels.iter().flat_map(|c| srgb_texel(c.truncate())).collect();
        Texture::new(
            format!("sky {}", ["+X", "-X", "+Y", "-Y", "+Z", "-Z"][f as usize]),
            size,
            size,
            rgba,
            ColorSpace::Srgb,
        )
    };
    Texture::cube("sky", [face(0)?, face(1)?, face(2)?, face(3)?, face(4)?, face(5)?])
}

// ─── Lettering ──────────────────────────────────────────────────────────────────────────

/// A 5 × 7 pixel font: rows top first, bit 4 the leftmost column.
const FONT: [(u8, [u8; 7]); 41] = [
    (b'A', [0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    (b'B', [0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110]),
    (b'C', [0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110]),
    (b'D', [0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11110]),
    (b'E', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111]),
    (b'F', [0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000]),
    (b'G', [0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111]),
    (b'H', [0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001]),
    (b'I', [0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    (b'J', [0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100]),
    (b'K', [0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001]),
    (b'L', [0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111]),
    (b'M', [0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001]),
    (b'N', [0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001]),
    (b'O', [0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    (b'P', [0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000]),
    (b'Q', [0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101]),
    (b'R', [0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001]),
    (b'S', [0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110]),
    (b'T', [0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100]),
    (b'U', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110]),
    (b'V', [0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100]),
    (b'W', [0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010]),
    (b'X', [0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001]),
    (b'Y', [0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100, 0b00100]),
    (b'Z', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111]),
    (b'0', [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110]),
    (b'1', [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110]),
    (b'2', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111]),
    (b'3', [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110]),
    (b'4', [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010]),
    (b'5', [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110]),
    (b'6', [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110]),
    (b'7', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000]),
    (b'8', [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110]),
    (b'9', [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100]),
    (b'-', [0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000]),
    (b'+', [0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000]),
    (b'.', [0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100]),
    (b'=', [0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000]),
    (b'/', [0b00001, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b10000]),
];

/// A character's glyph (case-insensitive); a space is blank, anything unknown a box.
fn glyph(c: u8) -> [u8; 7] {
    if c == b' ' {
        return [0; 7];
    }
    let c = c.to_ascii_uppercase();
    FONT.iter().find(|(k, _)| *k == c).map_or([0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111], |g| g.1)
}

/// Lines of text placed in texel space: glyphs 5 × 7 pixels on a 6 × 9 pitch, each glyph
/// pixel a `scale × scale` square, every line centred horizontally, the block centred in
/// the rectangle it was fitted to.
struct TextBlock<'a> {
    lines: &'a [&'a str],
    origin: Vec2,
    scale: f32,
    columns: f32,
}

impl<'a> TextBlock<'a> {
    /// The largest block of `lines` that fits `rect` (`[x0, y0, x1, y1]`, texels).
    fn fit(lines: &'a [&'a str], rect: [f32; 4]) -> Self {
        let columns = (lines.iter().map(|l| l.len()).max().unwrap_or(0) as f32 * 6.0 - 1.0).max(1.0);
        let rows = (lines.len() as f32 * 9.0 - 2.0).max(1.0);
        let (w, h) = ((rect[2] - rect[0]).max(0.0), (rect[3] - rect[1]).max(0.0));
        let scale = (w / columns).min(h / rows).max(1e-3);
        let origin = Vec2::new(rect[0] + 0.5 * (w - columns * scale), rect[1] + 0.5 * (h - rows * scale));
        Self { lines, origin, scale, columns }
    }

    /// Whether texel-space point (x, y) is on a glyph's ink.
    fn ink(&self, x: f32, y: f32) -> bool {
        let gy = (y - self.origin.y) / self.scale;
        if gy < 0.0 {
            return false;
        }
        let line = (gy / 9.0) as usize;
        let row = gy - 9.0 * line as f32;
        let Some(text) = self.lines.get(line) else { return false };
        let len = text.len() as f32 * 6.0 - 1.0;
        let gx = (x - self.origin.x) / self.scale - 0.5 * (self.columns - len);
        if row >= 7.0 || gx < 0.0 || gx >= len {
            return false;
        }
        let (index, column) = ((gx / 6.0) as usize, gx as usize % 6);
        column < 5 && (glyph(text.as_bytes()[index])[row as usize] >> (4 - column)) & 1 == 1
    }
}

// ─── Shared helpers ─────────────────────────────────────────────────────────────────────

/// Averages `f(x, y)` over `n × n` stratified points of every texel, in texel coordinates
/// (texel `(i, j)` spans `[i, i + 1) × [j, j + 1)`), row-major from the top: anti-aliasing
/// for hard-edged patterns.
fn supersample(width: u32, height: u32, n: u32, f: impl Fn(f32, f32) -> Vec4) -> Vec<Vec4> {
    let n = n.max(1);
    let step = 1.0 / n as f32;
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let mut sum = Vec4::ZERO;
            for j in 0..n {
                for i in 0..n {
                    sum += f(x as f32 + (i as f32 + 0.5) * step, y as f32 + (j as f32 + 0.5) * step);
                }
            }
            out.push(sum * (step * step));
        }
    }
    out
}

/// Already-encoded RGBA values in [0, 1] as bytes.
fn to_bytes(texels: &[Vec4]) -> Vec<u8> {
    texels.iter().flat_map(|c| c.to_array().map(unorm8)).collect()
}

/// A wrap-around blur (three box passes of `radius` texels each way, close to a Gaussian).
fn blur_wrap(field: &[f32], width: u32, height: u32, radius: u32) -> Vec<f32> {
    let (w, h, r) = (width as i64, height as i64, radius as i64);
    let norm = 1.0 / (2 * r + 1) as f32;
    let mut a = field.to_vec();
    let mut b = vec![0.0; a.len()];
    for _ in 0..3 {
        for y in 0..h {
            for x in 0..w {
                let sum: f32 = (-r..=r).map(|k| a[(y * w + (x + k).rem_euclid(w)) as usize]).sum();
                b[(y * w + x) as usize] = sum * norm;
            }
        }
        for y in 0..h {
            for x in 0..w {
                let sum: f32 = (-r..=r).map(|k| b[((y + k).rem_euclid(h) * w + x) as usize]).sum();
                a[(y * w + x) as usize] = sum * norm;
            }
        }
    }
    a
}

/// Encodes a linear value as an sRGB byte.
fn srgb8(linear: f32) -> u8 {
    let x = linear.clamp(0.0, 1.0);
    unorm8(if x <= 0.003_130_8 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 })
}

/// A linear RGB colour as an opaque sRGB texel.
fn srgb_texel(c: Vec3) -> [u8; 4] {
    [srgb8(c.x), srgb8(c.y), srgb8(c.z), 255]
}

/// HSV (each in [0, 1], hue wrapping) to RGB.
fn hsv(h: f32, s: f32, v: f32) -> Vec3 {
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

    // ─── teaching-scene generators ──────────────────────────────────────────────────────

    fn channel(tex: &Texture, c: usize) -> Vec<u8> {
        tex.rgba8.chunks(4).map(|t| t[c]).collect()
    }

    #[test]
    fn sky_cube_is_a_six_layer_cube_with_sky_above_and_ground_below() {
        let sky = sky_cube(32).unwrap();
        assert_eq!((sky.layers, sky.width, sky.height), (6, 32, 32));
        assert!(sky.is_cube());
        assert_eq!(sky.color_space, ColorSpace::Srgb);
        assert_eq!(sky.rgba8.len(), 6 * 32 * 32 * 4);
        let face_texel = |face: usize, x: usize, y: usize| {
            let i = ((face * 32 + y) * 32 + x) * 4;
            [sky.rgba8[i], sky.rgba8[i + 1], sky.rgba8[i + 2]]
        };
        let zenith = face_texel(2, 16, 16);
        assert!(zenith[2] > zenith[0] + 60, "the +Y face is blue sky: {zenith:?}");
        let nadir = face_texel(3, 8, 8);
        assert!(nadir[0] > nadir[2], "the -Y face is warm ground: {nadir:?}");
        // Side faces: sky in the top rows (v = 0 is the top), ground in the bottom rows.
        for face in [0, 1, 4, 5] {
            let (top, bottom) = (face_texel(face, 16, 2), face_texel(face, 16, 29));
            assert!(top[2] > top[0] && bottom[0] > bottom[2], "face {face}: top {top:?}, bottom {bottom:?}");
        }
        assert!(sky_cube(0).is_err());
    }

    #[test]
    fn sky_shows_the_sun_where_sky_sun_direction_points() {
        let sun = sky_radiance(sky_sun_direction());
        assert!(sun.min_element() > 0.85, "sun disc {sun}");
        let away = sky_radiance(Vec3::new(0.4, 0.5, -0.75));
        assert!(away.x < 0.6, "sky away from the sun {away}");
        assert!(sky_sun_direction().y > 0.0 && (sky_sun_direction().length() - 1.0).abs() < 1e-6);
        let sky = sky_cube(64).unwrap();
        let (face, uv) = cube_face_uv(sky_sun_direction());
        let (x, y) = ((uv.x * 64.0) as usize, (uv.y * 64.0) as usize);
        let i = ((face as usize * 64 + y) * 64 + x) * 4;
        assert!(sky.rgba8[i..i + 3].iter().all(|&b| b > 230), "sun texel {:?}", &sky.rgba8[i..i + 3]);
    }

    #[test]
    fn cube_faces_follow_the_standard_orientation() {
        let axes = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
        // (u grows toward, v grows toward), as documented.
        let growth = [
            (Vec3::NEG_Z, Vec3::NEG_Y),
            (Vec3::Z, Vec3::NEG_Y),
            (Vec3::X, Vec3::Z),
            (Vec3::X, Vec3::NEG_Z),
            (Vec3::X, Vec3::NEG_Y),
            (Vec3::NEG_X, Vec3::NEG_Y),
        ];
        for face in 0..6u32 {
            let f = face as usize;
            assert!(cube_face_direction(face, 0.5, 0.5).abs_diff_eq(axes[f], 1e-6));
            let du = cube_face_direction(face, 0.6, 0.5) - cube_face_direction(face, 0.4, 0.5);
            let dv = cube_face_direction(face, 0.5, 0.6) - cube_face_direction(face, 0.5, 0.4);
            assert!(du.normalize().dot(growth[f].0) > 0.99, "face {face}: u grows along {du}");
            assert!(dv.normalize().dot(growth[f].1) > 0.99, "face {face}: v grows along {dv}");
        }
        for i in 0..40 {
            for j in 0..40 {
                let (u, v) = ((i as f32 + 0.5) / 40.0, (j as f32 + 0.5) / 40.0);
                for face in 0..6 {
                    let (back, uv) = cube_face_uv(cube_face_direction(face, u, v));
                    assert_eq!(back, face);
                    assert!(uv.abs_diff_eq(Vec2::new(u, v), 1e-5), "face {face} ({u}, {v}) -> {uv}");
                }
            }
        }
    }

    #[test]
    fn tile_maps_agree_and_grout_is_dull() {
        let (w, h) = (64, 64);
        let height = tile_height(w, h);
        assert!(height.iter().all(|v| (0.0..=1.0).contains(v)));
        assert_tiles(&height, w as usize, h as usize);
        let spec = tile_specular(w, h).unwrap();
        let diffuse = tile_diffuse(w, h).unwrap();
        assert_eq!((spec.color_space, diffuse.color_space), (ColorSpace::Srgb, ColorSpace::Srgb));
        let (mut grout, mut faces) = (0, 0);
        for (i, &v) in height.iter().enumerate() {
            let [r, _, b, _] = spec.texel(i as i64 % w as i64, i as i64 / w as i64);
            if v < 0.05 {
                assert!(r < 20, "grout texel {i} is shiny: {r}");
                grout += 1;
            } else if v > 0.85 {
                assert!(r > 200, "tile texel {i} is dull: {r}");
                faces += 1;
                if b < 150 {
                    assert!(r > b + 60, "a gold tile reflects gold");
                }
            }
        }
        assert!(grout > 100 && faces > 1000, "{grout} grout and {faces} face texels");
        assert!(brick_specular(32, 32).is_ok() && dimple_gloss(32, 16).is_ok());
    }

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

    #[test]
    fn emission_is_glowing_text_on_black() {
        let tex = emission_text("e", 128, 64, &["AB"], Vec3::new(1.0, 0.5, 0.1), [0.1, 0.1, 0.9, 0.9], true).unwrap();
        assert_eq!(tex.color_space, ColorSpace::Srgb);
        let red = channel(&tex, 0);
        let black = red.iter().filter(|&&v| v < 8).count();
        let bright = red.iter().filter(|&&v| v > 200).count();
        assert!(black > red.len() / 3, "mostly dark: {black}");
        assert!(bright > 50, "glyphs glow: {bright}");
        assert!(tex.texel(0, 0)[0] < 8, "outside the frame is black");
        let label = text_label("l", 64, 16, &["F"], Vec3::ZERO, Vec3::ONE).unwrap();
        assert!(channel(&label, 0).iter().any(|&v| v < 50) && label.texel(0, 0)[0] == 255);
    }

    #[test]
    fn text_is_drawn_upright_and_unmirrored() {
        // "F": its top bar reaches the right, its foot does not.
        let lines = ["F"];
        let block = TextBlock::fit(&lines, [0.0, 0.0, 50.0, 70.0]);
        assert!(block.ink(45.0, 5.0), "top bar reaches the right");
        assert!(!block.ink(45.0, 65.0), "bottom right is empty");
        assert!(block.ink(5.0, 65.0), "the stem reaches the bottom left");
        assert!(!block.ink(25.0, 45.0), "between the arms and below the middle bar is empty");
        assert_eq!(glyph(b'f'), glyph(b'F'));
        assert_eq!(glyph(b' '), [0; 7]);
    }

    #[test]
    fn heights_from_text_and_planet_are_in_range() {
        let h = emboss_height(64, 64, &["AB"]);
        assert_eq!(h.len(), 64 * 64);
        assert!(h.iter().all(|v| (0.0..=1.0).contains(v)));
        assert!(h.iter().any(|&v| v > 0.7) && h.iter().any(|&v| v < 0.2));
        assert_tiles(&h, 64, 64);
        let planet = planet_diffuse(64, 32).unwrap();
        assert!(planet.texel(10, 0)[2] > 200, "ice at the pole");
    }

    #[test]
    fn object_space_map_matches_the_tangent_space_map_through_the_sphere_frame() {
        let (w, h) = (64u32, 32u32);
        let field = dimple_height(w, h);
        let tangent = normal_map_from_height("t", &field, w, h, 4.0).unwrap();
        let object = sphere_object_normal_map("o", &field, w, h, 4.0).unwrap();
        assert_eq!(object.color_space, ColorSpace::Linear);
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let [t, b, n] = sphere_frame((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let ts = decode_normal(tangent.texel(x, y));
                let expected = (ts.x * t + ts.y * b + ts.z * n).normalize();
                let got = decode_normal(object.texel(x, y));
                assert!(got.abs_diff_eq(expected, 0.02), "texel ({x}, {y}): {got} vs {expected}");
            }
        }
        // A flat height gives the radial direction.
        let flat = sphere_object_normal_map("f", &[0.5; 8 * 4], 8, 4, 4.0).unwrap();
        let [_, _, n] = sphere_frame(0.5 / 8.0, 1.5 / 4.0);
        assert!(decode_normal(flat.texel(0, 1)).abs_diff_eq(n, 0.01));
        assert!(sphere_object_normal_map("f", &[0.5; 3], 2, 2, 1.0).is_err());
    }

    #[test]
    fn sphere_frame_is_the_mikktspace_frame_of_uv_sphere() {
        let mesh = crate::scene::shapes::uv_sphere("s", 1.0, 32, 16).with_tangents().unwrap();
        for i in 0..mesh.positions.len() {
            let uv = mesh.uvs[i];
            if uv.y < 0.1 || uv.y > 0.9 {
                continue; // pole fans: MikkTSpace averages over the fan
            }
            let [t, b, n] = sphere_frame(uv.x, uv.y);
            let tan = mesh.tangents[i];
            assert!(n.abs_diff_eq(mesh.normals[i], 1e-4), "vertex {i}: normal");
            assert!(tan.truncate().dot(t) > 0.99, "vertex {i} at {uv}: tangent {tan} vs {t}");
            assert_eq!(tan.w, 1.0);
            assert!(n.cross(t).abs_diff_eq(b, 1e-5));
        }
    }

    fn room_bake() -> (Bake, [BakeSurface; 2]) {
        let bake = Bake {
            light_position: Vec3::new(0.0, 2.0, 0.0),
            light_color: Vec3::splat(3.0),
            attenuation: Vec3::new(1.0, 0.0, 0.1),
            light_radius: 0.2,
            ambient: Vec3::splat(0.1),
            spheres: vec![(Vec3::new(1.0, 0.5, 0.0), 0.5)],
            planes: vec![(Vec3::ZERO, Vec3::Y), (Vec3::new(-2.0, 0.0, 0.0), Vec3::X)],
        };
        let floor = BakeSurface::Rect {
            atlas_min: Vec2::new(0.0, 0.0),
            atlas_max: Vec2::new(0.5, 1.0),
            origin: Vec3::new(-2.0, 0.0, -2.0),
            u_edge: Vec3::new(4.0, 0.0, 0.0),
            v_edge: Vec3::new(0.0, 0.0, 4.0),
        };
        let sphere = BakeSurface::Sphere { center: Vec3::new(1.0, 0.5, 0.0), radius: 0.5 };
        (bake, [floor, sphere])
    }

    #[test]
    fn light_map_bake_lights_shadows_and_darkens_corners() {
        let (bake, [floor, _]) = room_bake();
        let (w, h) = (64u32, 32u32);
        let texels = bake_light_map(w, h, &[floor], &bake).unwrap();
        assert_eq!(texels.len(), (w * h) as usize);
        assert!(texels.iter().all(|c| c.is_finite() && c.min_element() >= 0.0));
        // Floor texel at world (x, z): s = (x + 2) / 4 over atlas u 0..0.5, t = (z + 2) / 4.
        let at = |x: f32, z: f32| {
            let (px, py) = (((x + 2.0) / 4.0 * 0.5 * w as f32) as usize, ((z + 2.0) / 4.0 * h as f32) as usize);
            texels[py.min(h as usize - 1) * w as usize + px.min(w as usize - 1)].x
        };
        let under_light = at(0.0, 0.0);
        assert!(under_light > 1.0, "a float map keeps HDR values: {under_light}");
        let shadowed = at(1.9, 0.0);
        assert!(shadowed < 0.5 * at(0.0, 1.9), "the sphere shadows the floor behind it: {shadowed}");
        assert!(at(-1.98, 1.9) < at(-1.0, 1.9), "the wall corner is darker ({} vs {})", at(-1.98, 1.9), at(-1.0, 1.9));
        // Outside every chart: ambient.
        assert_eq!(texels[(h as usize / 2) * w as usize + w as usize - 1], bake.ambient);
        let tex = light_map_float("lm", w, h, &texels).unwrap();
        assert_eq!((tex.color_space, tex.rgba32f.len()), (ColorSpace::Float, (w * h * 4) as usize));
        let srgb = light_map_srgb("lm", w, h, &texels).unwrap();
        assert_eq!(srgb.color_space, ColorSpace::Srgb);
    }

    #[test]
    fn light_map_bake_of_a_sphere_lights_its_top() {
        let (bake, [_, sphere]) = room_bake();
        let texels = bake_light_map(32, 16, &[sphere], &bake).unwrap();
        let top = texels[32 + 16].x;
        let bottom = texels[14 * 32 + 16].x;
        assert!(top > 4.0 * bottom, "top {top} vs bottom {bottom}");
        assert!(bottom > 0.0 && bottom < bake.ambient.x, "the floor occludes the underside: {bottom}");
    }

    #[test]
    fn light_map_bake_rejects_bad_input() {
        let (bake, [floor, _]) = room_bake();
        assert!(bake_light_map(0, 4, &[floor], &bake).is_err());
        let flat = BakeSurface::Rect {
            atlas_min: Vec2::ZERO,
            atlas_max: Vec2::ONE,
            origin: Vec3::ZERO,
            u_edge: Vec3::X,
            v_edge: Vec3::X,
        };
        assert!(bake_light_map(4, 4, &[flat], &bake).is_err());
        let outside = BakeSurface::Rect {
            atlas_min: Vec2::ZERO,
            atlas_max: Vec2::splat(1.5),
            origin: Vec3::ZERO,
            u_edge: Vec3::X,
            v_edge: Vec3::Z,
        };
        assert!(bake_light_map(4, 4, &[outside], &bake).is_err());
        let dark = Bake { attenuation: Vec3::ZERO, ..bake.clone() };
        assert!(bake_light_map(4, 4, &[floor], &dark).is_err());
        let nan = Bake { ambient: Vec3::NAN, ..bake };
        assert!(bake_light_map(4, 4, &[floor], &nan).is_err());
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
