//! Tileable surface patterns, each a set of maps that line up because they share one
//! layout function: running-bond bricks (height, colour, specular), staggered dimples
//! (height, colour, gloss), glazed tiles in grout (colour, specular, height), peened metal
//! (height), and a planet colour map for the uv sphere.

use glam::Vec3;

use super::common::{colour_texel, hash01, map_texels, smoothstep, unorm8, value_noise};
use crate::scene::{ColorSpace, Texture};

// ─── Bricks ─────────────────────────────────────────────────────────────────────────────

/// Brick courses per tile (tile = the whole image).
const BRICK_ROWS: f32 = 4.0;
/// Bricks per course; alternate courses are shifted by half a brick.
const BRICKS_PER_ROW: f32 = 2.0;
/// Half-width of a mortar groove, in tile units (≈ 6 texels at 512).
const MORTAR: f32 = 0.012;
/// Width of the rounded brick edge between groove and brick face, in tile units.
const BEVEL: f32 = 0.03;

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

// ─── Dimples ────────────────────────────────────────────────────────────────────────────

/// Dimple columns across a dimple tile; rows follow from the image's aspect ratio.
const DIMPLE_COLUMNS: u32 = 24;
/// Dimple radius, in cell units (a cell is 1 × 1).
const DIMPLE_RADIUS: f32 = 0.34;
/// How far a dimple's bottom sits below the surrounding surface (height units).
const DIMPLE_DEPTH: f32 = 0.65;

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

// ─── Glazed tiles ───────────────────────────────────────────────────────────────────────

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

// ─── Peened metal ───────────────────────────────────────────────────────────────────────

/// A tileable field of smooth random bumps in [0, 1] (value noise, periods 8, 16 and 32 over
/// the tile): a peened metal whose normals spread continuously over the whole surface, with
/// no flat patches — the kind of normal distribution Toksvig's single widened lobe describes.
pub fn peened_height(width: u32, height: u32) -> Vec<f32> {
    map_texels(width, height, |s, t| {
        0.5 * value_noise(s, t, 8, 71) + 0.3 * value_noise(s, t, 16, 72) + 0.2 * value_noise(s, t, 32, 73)
    })
}

// ─── Planet ─────────────────────────────────────────────────────────────────────────────

/// A sphere-ready "planet" colour map (sRGB): value-noise continents in green and brown,
/// oceans from deep to shallow blue, white polar caps. The noise wraps in u, so the
/// sphere's seam is invisible; use a 2:1 image for [`crate::scene::shapes::uv_sphere`].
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ColorSpace;
    use crate::scene::procedural::normal_map_from_height;
    use crate::scene::procedural::testing::assert_tiles;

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
}
